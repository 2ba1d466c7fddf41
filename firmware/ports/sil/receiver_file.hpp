// Receiver parameter files (receivers/<name>.toml): what a receiver's designer sets, read with
// the same strictness as scenarios (an unknown key, a wrong type, a missing or out-of-range
// value is an error naming the file, the line and the key; `[receiver] base` inheritance,
// key by key). receivers/paper.toml documents every key. The SIL port reads these itself: the
// firmware side shares nothing with the truth world but the message contract.
#pragma once
#include <stdexcept>
#include <string>

#include "oscnav/on_config.h"

namespace oscnav::sil {

class ReceiverFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Receiver {
  std::string name;
  std::string description;
  std::string source_path;
  on_config config{};
};

// Loads and validates a receiver file; throws ReceiverFileError.
Receiver load_receiver(const std::string& path);

}  // namespace oscnav::sil
