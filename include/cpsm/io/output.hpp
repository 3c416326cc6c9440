#pragma once
// Writing output files so that they are never half-written or misdirected: every path is
// checked before any work is done, and every file goes to a temporary file created exclusively
// (unique name, O_EXCL) in its own directory, is flushed to disk and renamed into place. A kill,
// a full disk, a symlink planted where a temporary might go or a concurrent run leaves either
// the previous file or a complete new one.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cpsm {

/// An output path that cannot be used, or a write that failed; names the path and the option.
class OutputError : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The files one command writes, all or nothing.
class OutputSet {
 public:
  /// `inputs` are the files the command reads: no output may be one of them.
  explicit OutputSet(std::vector<std::string> inputs = {});

  /// Checks an output path before any work: its directory exists and is writable, the path is
  /// not a directory nor any other non-regular file, a file can be created there (a probe is
  /// created and removed: no read-only or pseudo file system, the name within its limit), and
  /// it is neither an input nor an output
  /// reserved already. Throws OutputError naming `option` (for example "--out") and the path.
  void reserve(const std::string& path, const std::string& option);
  /// More files the command reads, known once its first input is read (a scenario's map YAML
  /// and image, a .scen's .map): throws OutputError naming the option where a reserved output
  /// is one of them.
  void add_inputs(const std::vector<std::string>& inputs);
  /// The contents of a reserved path, kept until commit().
  void stage(const std::string& path, std::string contents);
  /// Writes every staged file: first all of them to temporary files (each flushed to disk),
  /// then renames them into place. On a failure before the renames nothing is replaced and the
  /// temporaries are removed. Returns the paths written, in staging order.
  std::vector<std::string> commit();

 private:
  struct Reserved {
    std::string path, option, key;
  };
  std::vector<std::string> input_keys_;
  std::vector<Reserved> reserved_;
  std::vector<std::pair<std::string, std::string>> staged_;
};

/// One file alone: checks the path as OutputSet::reserve does, then writes it as commit() does.
void write_file_atomically(const std::string& path, const std::string& contents);

}  // namespace cpsm
