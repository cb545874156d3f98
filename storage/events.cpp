#include "storage/events.hpp"

#include <capnp/message.h>
#include <capnp/serialize.h>
#include <kj/exception.h>

#include <cstring>

#include "storage/errors.hpp"
#include "storage/events.capnp.h"
#include "storage/overloaded.hpp"

namespace chute::storage {
namespace {

// Cap'n Proto Text is not NUL-safe as a C string; copy by size.
std::string text(capnp::Text::Reader t) {
  return std::string(t.begin(), t.size());
}

// Keeps the size, so an embedded NUL cannot cut a string short.
kj::StringPtr ptr(const std::string& s) {
  return kj::StringPtr(s.c_str(), s.size());
}

void build(schema::Event::Builder e, const Event& event) {
  e.setSequence(event.sequence);
  e.setWallTimeNs(event.wall_time_ns);
  std::visit(Overloaded{
                 [&](const RunCreated& r) {
                   auto b = e.initRunCreated();
                   b.setRunId(ptr(r.run_id));
                   b.setManifest(ptr(r.manifest));
                 },
                 [&](const Advanced& r) {
                   auto b = e.initAdvanced();
                   b.setFromStep(r.from_step);
                   b.setToStep(r.to_step);
                   b.setDigest(ptr(r.digest));
                   b.setRanks(r.ranks);
                   b.setThreads(r.threads);
                   b.setMessages(r.messages);
                   b.setExchangeBytes(r.exchange_bytes);
                   b.setCommNanoseconds(r.comm_nanoseconds);
                   b.setBuild(ptr(r.build));
                 },
                 [&](const Checkpointed& r) {
                   auto b = e.initCheckpointed();
                   b.setStep(r.step);
                   b.setDigest(ptr(r.digest));
                   b.setAddress(ptr(r.address));
                   b.setProfilesSha256(ptr(r.profiles_sha256));
                 },
                 [&](const ProfilesWritten& r) {
                   auto b = e.initProfilesWritten();
                   b.setFromStep(r.from_step);
                   b.setToStep(r.to_step);
                   b.setFromTime(r.from_time);
                   b.setToTime(r.to_time);
                   b.setFile(ptr(r.file));
                   b.setSha256(ptr(r.sha256));
                 },
                 [&](const Finished& r) {
                   auto b = e.initFinished();
                   b.setStep(r.step);
                   b.setDigest(ptr(r.digest));
                 },
                 [&](const Failed& r) {
                   auto b = e.initFailed();
                   b.setReason(ptr(r.reason));
                   b.setStep(r.step);
                 },
                 [&](const Forked& r) {
                   auto b = e.initForked();
                   b.setParentRunId(ptr(r.parent_run_id));
                   b.setParentStep(r.parent_step);
                   b.setParentCheckpoint(ptr(r.parent_checkpoint));
                   b.setOverrides(ptr(r.overrides));
                   b.setNote(ptr(r.note));
                 },
                 [&](const Sliced& r) {
                   auto b = e.initSliced();
                   b.setFromStep(r.from_step);
                   b.setToStep(r.to_step);
                   b.setOutputFile(ptr(r.output_file));
                   b.setSha256(ptr(r.sha256));
                 },
                 [&](const Stopped& r) {
                   auto b = e.initStopped();
                   b.setReason(ptr(r.reason));
                   b.setStep(r.step);
                 },
                 [&](const FlowStarted& r) { e.initFlowStarted().setStep(r.step); },
             },
             event.body);
}

EventBody read_body(schema::Event::Reader e, std::string_view source) {
  using W = schema::Event::Which;
  switch (e.which()) {
    case W::RUN_CREATED: {
      auto r = e.getRunCreated();
      return RunCreated{text(r.getRunId()), text(r.getManifest())};
    }
    case W::ADVANCED: {
      auto r = e.getAdvanced();
      return Advanced{r.getFromStep(), r.getToStep(), text(r.getDigest()), r.getRanks(),
                      r.getThreads(), r.getMessages(), r.getExchangeBytes(),
                      r.getCommNanoseconds(), text(r.getBuild())};
    }
    case W::CHECKPOINTED: {
      auto r = e.getCheckpointed();
      return Checkpointed{r.getStep(), text(r.getDigest()), text(r.getAddress()),
                          text(r.getProfilesSha256())};
    }
    case W::PROFILES_WRITTEN: {
      auto r = e.getProfilesWritten();
      return ProfilesWritten{r.getFromStep(), r.getToStep(),     r.getFromTime(),
                             r.getToTime(),   text(r.getFile()), text(r.getSha256())};
    }
    case W::FINISHED: {
      auto r = e.getFinished();
      return Finished{r.getStep(), text(r.getDigest())};
    }
    case W::FAILED: {
      auto r = e.getFailed();
      return Failed{text(r.getReason()), r.getStep()};
    }
    case W::FORKED: {
      auto r = e.getForked();
      return Forked{text(r.getParentRunId()), r.getParentStep(), text(r.getParentCheckpoint()),
                    text(r.getOverrides()), text(r.getNote())};
    }
    case W::SLICED: {
      auto r = e.getSliced();
      return Sliced{r.getFromStep(), r.getToStep(), text(r.getOutputFile()), text(r.getSha256())};
    }
    case W::STOPPED: {
      auto r = e.getStopped();
      return Stopped{text(r.getReason()), r.getStep()};
    }
    case W::FLOW_STARTED:
      return FlowStarted{e.getFlowStarted().getStep()};
  }
  throw CorruptDataError(std::string(source) + ": unknown record kind " +
                         std::to_string(static_cast<unsigned>(e.which())) +
                         " (written by a newer Chute?)");
}

}  // namespace

std::string_view event_kind(const EventBody& body) {
  return std::visit(Overloaded{
                        [](const RunCreated&) { return std::string_view("run-created"); },
                        [](const Advanced&) { return std::string_view("advanced"); },
                        [](const Checkpointed&) { return std::string_view("checkpointed"); },
                        [](const ProfilesWritten&) { return std::string_view("profiles-written"); },
                        [](const Finished&) { return std::string_view("finished"); },
                        [](const Failed&) { return std::string_view("failed"); },
                        [](const Forked&) { return std::string_view("forked"); },
                        [](const Sliced&) { return std::string_view("sliced"); },
                        [](const Stopped&) { return std::string_view("stopped"); },
                        [](const FlowStarted&) { return std::string_view("flow-started"); },
                    },
                    body);
}

std::string encode_event(const Event& event) {
  capnp::MallocMessageBuilder message;
  build(message.initRoot<schema::Event>(), event);
  kj::Array<capnp::word> flat = capnp::messageToFlatArray(message);
  return std::string(flat.asChars().begin(), flat.asChars().size());
}

Event decode_event(std::string_view bytes, std::string_view source) {
  if (bytes.empty() || bytes.size() % sizeof(capnp::word) != 0) {
    throw CorruptDataError(std::string(source) + ": record of " + std::to_string(bytes.size()) +
                           " bytes is not a whole number of 8-byte words");
  }
  // Records are small: always copy into word-aligned storage for the reader.
  kj::Array<capnp::word> words = kj::heapArray<capnp::word>(bytes.size() / sizeof(capnp::word));
  std::memcpy(words.begin(), bytes.data(), bytes.size());
  capnp::ReaderOptions options;
  options.traversalLimitInWords = 2 * words.size() + 64;
  try {
    capnp::FlatArrayMessageReader reader(words, options);
    if (reader.getEnd() != words.end()) {
      throw CorruptDataError(std::string(source) + ": unexpected bytes after the record message");
    }
    auto e = reader.getRoot<schema::Event>();
    return Event{e.getSequence(), e.getWallTimeNs(), read_body(e, source)};
  } catch (const kj::Exception& e) {
    throw CorruptDataError(std::string(source) +
                           ": malformed Cap'n Proto record: " + e.getDescription().cStr());
  }
}

}  // namespace chute::storage
