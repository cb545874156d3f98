// Exceptions thrown by the storage layer. Every message names the file (or run) involved
// and what was wrong with it, so the CLI can print it as is.
#pragma once

#include <stdexcept>
#include <string>

namespace chute::storage {

class StorageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Stored bytes are damaged or are not what their name promises (bad hash, bad CRC,
// truncated compression frame, malformed message). Never repaired silently.
class CorruptDataError : public StorageError {
 public:
  using StorageError::StorageError;
};

// An object, run or file that was asked for does not exist.
class NotFoundError : public StorageError {
 public:
  using StorageError::StorageError;
};

// Another process holds the run's writer lock.
class RunLockedError : public StorageError {
 public:
  using StorageError::StorageError;
};

}  // namespace chute::storage
