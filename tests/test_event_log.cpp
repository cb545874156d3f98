// Event log: CRC32C, framing, torn-tail recovery, corruption detection, fold, formatting.
#include <catch2/catch.hpp>

#include <fstream>

#include "storage/crc32c.hpp"
#include "storage/errors.hpp"
#include "storage/event_format.hpp"
#include "storage/event_log.hpp"
#include "storage/run_status.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute::storage;
using chute::test::ScratchDir;

namespace {

const std::string kDigestA(64, 'a');
const std::string kDigestB(64, 'b');
const std::string kAddress(64, 'c');

// One of every record kind, with text that needs escaping when printed.
std::vector<EventBody> every_kind() {
  return {
      RunCreated{"0123456789abcdef", "[run]\nangle_deg = 22.0\n"},
      Advanced{0, 20000, kDigestA},
      Checkpointed{20000, kDigestA, kAddress},
      ProfilesWritten{0, 20000, 0.0, 1.0, "profiles.h5"},
      Failed{"NaN in \"velocity\"\nat particle 7", 20001},
      Forked{"fedcba9876543210", 20000, kAddress, "run.angle_deg = 25.0", "steeper"},
      Sliced{10000, 20000, "slice-10000-20000.dump"},
      Finished{40000, kDigestB},
      Stopped{"SIGTERM", 30000},
      FlowStarted{20000},
  };
}

}  // namespace

TEST_CASE("crc32c matches the Castagnoli check values", "[storage][event_log]") {
  REQUIRE(crc32c("123456789") == 0xE3069283u);
  REQUIRE(crc32c("") == 0u);
  // RFC 3720 (iSCSI) appendix B.4 vectors.
  REQUIRE(crc32c(std::string(32, '\0')) == 0x8A9136AAu);
  REQUIRE(crc32c(std::string(32, '\xff')) == 0x62A8AB43u);
  std::string ascending(32, '\0');
  for (int i = 0; i < 32; ++i) ascending[i] = static_cast<char>(i);
  REQUIRE(crc32c(ascending) == 0x46DD794Eu);
  // Extending matches hashing the concatenation, at every split (exercises the 8-byte path).
  const std::string text = "The quick brown fox jumps over the lazy dog, twice over.";
  for (std::size_t split = 0; split <= text.size(); ++split) {
    const std::uint32_t head = crc32c(text.substr(0, split));
    const std::string tail = text.substr(split);
    REQUIRE(crc32c_extend(head, tail.data(), tail.size()) == crc32c(text));
  }
}

TEST_CASE("every event kind survives the log", "[storage][event_log]") {
  ScratchDir dir;
  const fs::path file = dir.path() / "events.log";
  {
    EventLog log = EventLog::open(file);
    REQUIRE(log.recovery_warning().empty());
    for (auto& body : every_kind()) log.append(body);
  }
  EventLog log = EventLog::open(file);
  REQUIRE(log.recovery_warning().empty());
  const auto bodies = every_kind();
  REQUIRE(log.events().size() == bodies.size());
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    REQUIRE(log.events()[i].sequence == i);
    REQUIRE(log.events()[i].body == bodies[i]);
    REQUIRE(log.events()[i].wall_time_ns > 1600000000LL * 1000000000LL);  // a real clock
  }
  REQUIRE(read_event_log(file).events == log.events());
}

TEST_CASE("a created log appears with its first record, and replaces only an empty one",
          "[storage][event_log]") {
  ScratchDir dir;
  const fs::path file = dir.path() / "events.log";
  const RunCreated first{"0123456789abcdef", "[run]\n"};
  {
    EventLog log = EventLog::create(file, first);
    REQUIRE(log.events().size() == 1);
    log.append(Advanced{0, 100, kDigestA});
  }
  REQUIRE(read_event_log(file).events.size() == 2);
  // no temporary is left beside it
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) entries += e.path() != file;
  CHECK(entries == 0);
  // a log with events is never replaced
  REQUIRE_THROWS_AS(EventLog::create(file, first), StorageError);
  REQUIRE(read_event_log(file).events.size() == 2);
  // an empty one (a creation killed before its first record) is
  { std::ofstream(file, std::ios::trunc); }
  EventLog again = EventLog::create(file, first);
  REQUIRE(again.events().size() == 1);
  CHECK(std::get<RunCreated>(again.events()[0].body) == first);
}

TEST_CASE("a torn final record is dropped with a warning", "[storage][event_log]") {
  ScratchDir dir;
  const fs::path file = dir.path() / "events.log";
  {
    EventLog log = EventLog::open(file);
    for (int i = 0; i < 3; ++i)
      log.append(Advanced{std::uint64_t(i), std::uint64_t(i + 1), kDigestA});
  }
  const std::string intact = chute::test::read_file(file);
  const std::string next = frame_record(encode_event(Event{3, 0, Finished{3, kDigestB}}));

  struct Tail {
    const char* name;
    std::string bytes;
    const char* reason;
  };
  std::string bad_crc = next;
  bad_crc.back() ^= 0x10;
  const std::vector<Tail> tails = {
      {"partial header", next.substr(0, 7), "incomplete frame header"},
      {"partial payload", next.substr(0, next.size() - 5), "runs past end of file"},
      {"bad CRC at end", bad_crc, "payload CRC mismatch in the final frame"},
      {"zeros", std::string(40, '\0'), "zero-filled tail"},
  };
  for (const auto& tail : tails) {
    INFO(tail.name);
    chute::test::overwrite_file(file, intact + tail.bytes);

    // A reader reports the torn tail but leaves the file alone (a writer may be mid-append).
    const LogContents seen = read_event_log(file);
    REQUIRE(seen.events.size() == 3);
    REQUIRE(seen.valid_bytes == intact.size());
    REQUIRE_THAT(seen.warning, Catch::Contains(tail.reason) &&
                                   Catch::Contains("at byte " + std::to_string(intact.size())));
    REQUIRE(chute::test::read_file(file) == intact + tail.bytes);

    // The writer cuts it off, then appends normally.
    {
      EventLog log = EventLog::open(file);
      REQUIRE_THAT(log.recovery_warning(), Catch::StartsWith("event log " + file.string() +
                                                             ": dropped a torn final record"));
      REQUIRE(log.events().size() == 3);
      REQUIRE(chute::test::read_file(file) == intact);
      REQUIRE(log.append(Finished{3, kDigestB}).sequence == 3);
    }
    EventLog reopened = EventLog::open(file);
    REQUIRE(reopened.recovery_warning().empty());
    REQUIRE(reopened.events().size() == 4);
    REQUIRE(reopened.events()[3].body == EventBody{Finished{3, kDigestB}});
  }
}

TEST_CASE("damage in the middle of a log is an error, never skipped", "[storage][event_log]") {
  ScratchDir dir;
  const fs::path file = dir.path() / "events.log";
  std::vector<std::size_t> starts;
  {
    EventLog log = EventLog::open(file);
    for (int i = 0; i < 4; ++i) {
      starts.push_back(fs::exists(file) ? fs::file_size(file) : 0);
      log.append(Advanced{std::uint64_t(i), std::uint64_t(i + 1), kDigestA});
    }
  }
  const std::string intact = chute::test::read_file(file);

  SECTION("flipped payload byte") {
    std::string damaged = intact;
    damaged[starts[1] + kFrameHeaderBytes + 20] ^= 0x04;
    chute::test::overwrite_file(file, damaged);
    REQUIRE_THROWS_WITH(EventLog::open(file),
                        Catch::Contains("record 1 at byte " + std::to_string(starts[1])) &&
                            Catch::Contains("fails its CRC32C check") &&
                            Catch::Contains(file.string()));
    REQUIRE_THROWS_AS(read_event_log(file), CorruptDataError);
    REQUIRE(chute::test::read_file(file) == damaged);  // nothing truncated
  }
  SECTION("flipped length byte") {
    // Without the length's own CRC this would read as a frame running past the end of the
    // file, i.e. a torn tail, and silently drop records 0..3.
    std::string damaged = intact;
    damaged[starts[0] + 2] ^= 0x01;
    chute::test::overwrite_file(file, damaged);
    REQUIRE_THROWS_WITH(EventLog::open(file), Catch::Contains("record 0 at byte 0") &&
                                                  Catch::Contains("damaged frame header"));
    REQUIRE(chute::test::read_file(file) == damaged);
  }
  SECTION("records out of sequence") {
    const std::string stray = frame_record(encode_event(Event{7, 0, Finished{4, kDigestB}}));
    chute::test::overwrite_file(file, intact + stray);
    REQUIRE_THROWS_WITH(EventLog::open(file), Catch::Contains("sequence number 7, expected 4"));
  }
  SECTION("a valid frame holding garbage") {
    chute::test::overwrite_file(file, intact + frame_record(std::string(16, '\x7f')));
    REQUIRE_THROWS_WITH(EventLog::open(file), Catch::Contains("record 4") &&
                                                  Catch::Contains("malformed Cap'n Proto record"));
  }
}

TEST_CASE("a run is the fold of its events", "[storage][event_log]") {
  std::vector<Event> events;
  auto add = [&](EventBody body) { events.push_back(Event{events.size(), 0, std::move(body)}); };
  add(RunCreated{"abcdef01", "manifest text"});
  add(Advanced{0, 100, kDigestA});
  add(Checkpointed{100, kDigestA, kAddress});
  add(ProfilesWritten{0, 100, 0.0, 0.005, "profiles.h5"});
  add(Failed{"out of memory", 150});

  RunStatus failed = fold(events);
  REQUIRE(failed.run_id == "abcdef01");
  REQUIRE(failed.manifest == "manifest text");
  REQUIRE(failed.last_step == 100);
  REQUIRE(failed.failure == Failed{"out of memory", 150});
  REQUIRE_FALSE(failed.finished);
  REQUIRE(failed.latest_checkpoint == CheckpointRef{100, kAddress, kDigestA});
  REQUIRE(failed.profiles.size() == 1);

  // Resumed from the checkpoint: redoes 100..200 (same digest at 100 is not a conflict),
  // checkpoints again, finishes.
  const std::string address2(64, 'd');
  add(Advanced{100, 200, kDigestB});
  add(Checkpointed{200, kDigestB, address2});
  add(Checkpointed{100, kDigestA, kAddress});
  add(Finished{200, kDigestB});
  RunStatus done = fold(events);
  REQUIRE_FALSE(done.failure);
  REQUIRE(done.finished);
  REQUIRE(done.finished_at == StepDigest{200, kDigestB});
  REQUIRE(done.last_step == 200);
  REQUIRE(done.latest_checkpoint == CheckpointRef{200, address2, kDigestB});
  REQUIRE(done.checkpoints.size() == 3);
  REQUIRE(done.checkpoint_at_or_before(199) == CheckpointRef{100, kAddress, kDigestA});
  REQUIRE_FALSE(done.checkpoint_at_or_before(99));
  REQUIRE(done.digests == std::vector<StepDigest>{{100, kDigestA}, {200, kDigestB}});
  REQUIRE(done.digest_at(200) == kDigestB);
  REQUIRE_FALSE(done.digest_at(150));
  REQUIRE(done.conflicting_steps.empty());
  REQUIRE_FALSE(done.fork);

  // A different digest for a step already recorded is a reproducibility failure.
  add(Advanced{100, 200, kDigestA});
  RunStatus conflicted = fold(events);
  REQUIRE(conflicted.conflicting_steps == std::vector<std::uint64_t>{200});
  REQUIRE(conflicted.digests.size() == 3);
  REQUIRE_FALSE(conflicted.finished);  // progress after Finished reopens the run

  // A stop on request is the latest outcome until the run makes progress again.
  add(Checkpointed{250, kDigestA, kAddress});
  add(Stopped{"SIGTERM", 250});
  RunStatus stopped = fold(events);
  REQUIRE(stopped.stop == Stopped{"SIGTERM", 250});
  REQUIRE_FALSE(stopped.finished);
  REQUIRE_FALSE(stopped.failure);
  add(Advanced{250, 300, kDigestB});
  REQUIRE_FALSE(fold(events).stop);

  std::vector<Event> forked{Event{0, 0, RunCreated{"child0", "m"}},
                            Event{1, 0, Forked{"abcdef01", 100, kAddress, "x = 1", ""}}};
  REQUIRE(fold(forked).fork == Forked{"abcdef01", 100, kAddress, "x = 1", ""});

  // The flow start: unset until recorded; a repeat of the same step (a start killed before
  // its first checkpoint, done again) is harmless; another step is a damaged log.
  std::vector<Event> flowing{Event{0, 0, RunCreated{"run0", "m"}}};
  REQUIRE_FALSE(fold(flowing).flow_start_step);
  flowing.push_back(Event{1, 0, FlowStarted{700}});
  flowing.push_back(Event{2, 0, FlowStarted{700}});
  REQUIRE(fold(flowing).flow_start_step == 700u);
  flowing.push_back(Event{3, 0, FlowStarted{701}});
  REQUIRE_THROWS_AS(fold(flowing), CorruptDataError);
  REQUIRE_THROWS_WITH(fold(flowing), Catch::Contains("flow-started records at steps 700 and 701"));
}

TEST_CASE("fold refuses logs that do not describe a run", "[storage][event_log]") {
  REQUIRE_THROWS_WITH(fold({}), Catch::Contains("empty"));
  REQUIRE_THROWS_WITH(fold({Event{0, 0, Advanced{0, 1, kDigestA}}}),
                      Catch::Contains("starts with advanced, expected run-created"));
  REQUIRE_THROWS_WITH(fold({Event{0, 0, RunCreated{"a", "m"}}, Event{1, 0, RunCreated{"a", "m"}}}),
                      Catch::Contains("second run-created"));
}

TEST_CASE("events format as one readable line each", "[storage][event_log]") {
  const std::int64_t t = 1700000000123456789LL;  // 2023-11-14T22:13:20.123Z
  REQUIRE(format_utc(0) == "1970-01-01T00:00:00.000Z");
  REQUIRE(format_utc(t) == "2023-11-14T22:13:20.123Z");

  const auto bodies = every_kind();
  std::vector<std::string> lines;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    lines.push_back(format_event(Event{i, t, bodies[i]}));
    REQUIRE(lines.back().find('\n') == std::string::npos);
  }
  const std::string prefix = "  2023-11-14T22:13:20.123Z  ";
  REQUIRE(lines[0] == "#0" + prefix + "run-created  run 0123456789abcdef  manifest 23 bytes");
  REQUIRE(lines[1] == "#1" + prefix + "advanced  steps 0 -> 20000  digest " + kDigestA);
  REQUIRE(lines[2] ==
          "#2" + prefix + "checkpointed  step 20000  digest " + kDigestA + "  object " + kAddress);
  REQUIRE(lines[3] ==
          "#3" + prefix + "profiles-written  steps 0 -> 20000  time 0 -> 1  file \"profiles.h5\"");
  REQUIRE(lines[4] ==
          "#4" + prefix + "failed  step 20001  reason \"NaN in \\\"velocity\\\"\\nat particle 7\"");
  REQUIRE(lines[5] == "#5" + prefix + "forked  from run fedcba9876543210 step 20000  object " +
                          kAddress + "  overrides \"run.angle_deg = 25.0\"  note \"steeper\"");
  REQUIRE(lines[6] ==
          "#6" + prefix + "sliced  steps 10000 -> 20000  file \"slice-10000-20000.dump\"");
  REQUIRE(lines[7] == "#7" + prefix + "finished  step 40000  digest " + kDigestB);
  REQUIRE(lines[8] == "#8" + prefix + "stopped  step 30000  reason \"SIGTERM\"");
  REQUIRE(lines[9] == "#9" + prefix + "flow-started  step 20000");
}

TEST_CASE("the SHA-256 of published files round-trips and folds into the status",
          "[storage][event_log][hardening]") {
  const std::string sha1(64, '1'), sha2(64, '2'), sha3(64, '3');
  const std::vector<EventBody> bodies = {
      RunCreated{"0123456789abcdef", "m"},
      Checkpointed{100, kDigestA, kAddress, sha1},
      Checkpointed{200, kDigestB, kAddress, sha2},
      ProfilesWritten{0, 200, 0.0, 1.0, "profiles.h5", sha3},
      Sliced{100, 200, "slices/100-200.h5", sha1},
  };
  std::vector<Event> events;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const Event e{i, 0, bodies[i]};
    const Event back = decode_event(encode_event(e), "test");
    REQUIRE(back == e);
    events.push_back(back);
  }
  // The file must have the hash published last: a checkpoint's, then the finished file's.
  RunStatus s = fold({events.begin(), events.begin() + 3});
  CHECK(s.profiles_sha256 == sha2);
  CHECK(s.latest_checkpoint->profiles_sha256 == sha2);
  s = fold(events);
  CHECK(s.profiles_sha256 == sha3);
  CHECK(s.slices.back().sha256 == sha1);
  // A log from before the hashes (empty fields) leaves nothing to check against.
  CHECK(fold({Event{0, 0, RunCreated{"x", "m"}}, Event{1, 0, Checkpointed{1, kDigestA, kAddress}}})
            .profiles_sha256.empty());
}

TEST_CASE("an Advanced record keeps its exchange counters and shows them per rank and step",
          "[storage][event_log]") {
  // 4 ranks over 1000 steps: 12 000 messages, 48 MB and 2 s in communication, summed
  Advanced a{1000, 2000, kDigestA, 4, 2, 12000, 48000000, 2000000000};
  const Event e{5, 0, a};
  const Event back = decode_event(encode_event(e), "test");
  REQUIRE(back == e);
  CHECK(std::get<Advanced>(back.body).messages == 12000);
  CHECK(std::get<Advanced>(back.body).exchange_bytes == 48000000);
  CHECK(std::get<Advanced>(back.body).comm_nanoseconds == 2000000000);
  const std::string line = format_event(back);
  CHECK(line.find("ranks 4 threads 2  per rank and step 3.00 messages 12000 bytes 500.0 us in "
                  "communication") != std::string::npos);
  // one process (or a log from before the counters): nothing per rank is shown
  a.ranks = 1;
  CHECK(format_event(Event{5, 0, a}).find("per rank") == std::string::npos);
  a.ranks = 4;
  a.messages = a.exchange_bytes = a.comm_nanoseconds = 0;
  CHECK(format_event(Event{5, 0, a}).find("per rank") == std::string::npos);
}

TEST_CASE("an Advanced record names the build that computed it, and older records name none",
          "[storage][event_log]") {
  Advanced a{1000, 2000, kDigestA, 1, 2};
  a.build = "7f4005f08ad0-dirty";
  const Event e{6, 0, a};
  const Event back = decode_event(encode_event(e), "test");
  REQUIRE(back == e);
  CHECK(std::get<Advanced>(back.body).build == "7f4005f08ad0-dirty");
  CHECK(format_event(back).find("ranks 1 threads 2  build 7f4005f08ad0-dirty") != std::string::npos);
  a.build.clear();  // as every record before the field was added reads back
  const Event old{6, 0, a};
  CHECK(decode_event(encode_event(old), "test") == old);
  CHECK(format_event(old).find("build") == std::string::npos);
}
