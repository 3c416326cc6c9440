#include <cpsm/io/output.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <functional>
#include <sys/stat.h>
#include <unistd.h>

namespace cpsm {

namespace fs = std::filesystem;

namespace {

/// A path's identity for comparing outputs with inputs: the canonical path (symlinks and `..`
/// resolved where they exist).
std::string identity(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::absolute(path).lexically_normal().string() : p.string();
}

fs::path directory_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

std::string errno_text() { return std::strerror(errno); }

/// Writes `contents` to a new temporary file beside `path` (mkstemp: a unique name, created
/// exclusively, so a planted file or symlink is never followed), flushed to disk. Returns its
/// name.
std::string temporary_pattern(const std::string& path) {
  return (directory_of(path) / fmt::format(".{}.cpsm-XXXXXX", fs::path(path).filename().string())).string();
}

/// Before any work: a file of the temporary's name can be created in the output's directory
/// (not a read-only or pseudo file system such as /proc, the name within the file system's
/// limit), found by creating one and removing it.
void probe_creatable(const std::string& path, const std::function<void(const std::string&)>& fail) {
  const long name_max = ::pathconf(directory_of(path).c_str(), _PC_NAME_MAX);
  const std::size_t longest = fs::path(temporary_pattern(path)).filename().string().size();
  if (name_max > 0 && longest > static_cast<std::size_t>(name_max)) {
    fail(fmt::format("the file name is too long here (at most {} bytes)", name_max - (longest - fs::path(path).filename().string().size())));
    return;
  }
  std::string name = temporary_pattern(path);
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    fail(fmt::format("no file can be created in {}: {}", directory_of(path).string(), errno_text()));
    return;
  }
  ::close(fd);
  ::unlink(name.c_str());
}

std::string write_temporary(const std::string& path, const std::string& contents) {
  std::string name = temporary_pattern(path);
  const int fd = ::mkstemp(name.data());
  if (fd < 0) throw OutputError(fmt::format("{}: cannot create a temporary file: {}", path, errno_text()));
  auto fail = [&](const std::string& what) {
    const std::string message = fmt::format("{}: {}: {}", path, what, errno_text());
    ::close(fd);
    ::unlink(name.c_str());
    throw OutputError(message);
  };
  // mkstemp creates the file 0600; a plan is as readable as any other file the user writes.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  if (::fchmod(fd, 0666 & ~mask) != 0) fail("cannot set the file's permissions");
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("cannot flush the file to disk");
  if (::close(fd) != 0) {
    const std::string message = fmt::format("{}: write failed: {}", path, errno_text());
    ::unlink(name.c_str());
    throw OutputError(message);
  }
  return name;
}

void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  ::fsync(fd);  // best effort: the rename is already atomic
  ::close(fd);
}

}  // namespace

OutputSet::OutputSet(std::vector<std::string> inputs) {
  for (const std::string& in : inputs) input_keys_.push_back(identity(in));
}

void OutputSet::reserve(const std::string& path, const std::string& option) {
  auto fail = [&](const std::string& why) { throw OutputError(fmt::format("{} {}: {}", option, path, why)); };
  if (path.empty()) fail("empty path");
  const fs::path dir = directory_of(path);
  std::error_code ec;
  const fs::file_status dir_status = fs::status(dir, ec);
  if (ec || !fs::exists(dir_status)) fail(fmt::format("the directory {} does not exist", dir.string()));
  if (!fs::is_directory(dir_status)) fail(fmt::format("{} is not a directory", dir.string()));
  if (::access(dir.c_str(), W_OK | X_OK) != 0) fail(fmt::format("the directory {} is not writable", dir.string()));
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) fail("is a directory");
  if (fs::exists(status) && !fs::is_regular_file(status)) fail("exists and is not a regular file");
  const std::string key = identity(path);
  for (const std::string& in : input_keys_) {
    if (in == key) fail("is also an input: it would be overwritten");
  }
  for (const Reserved& r : reserved_) {
    if (r.key == key) fail(fmt::format("is also the output of {}", r.option));
  }
  probe_creatable(path, fail);
  reserved_.push_back({path, option, key});
}

void OutputSet::add_inputs(const std::vector<std::string>& inputs) {
  for (const std::string& in : inputs) {
    const std::string key = identity(in);
    for (const Reserved& r : reserved_) {
      if (r.key == key) throw OutputError(fmt::format("{} {}: is also an input ({}): it would be overwritten", r.option, r.path, in));
    }
    input_keys_.push_back(key);
  }
}

void OutputSet::stage(const std::string& path, std::string contents) {
  bool known = false;
  for (const Reserved& r : reserved_) known = known || r.path == path;
  if (!known) throw std::logic_error("OutputSet::stage: " + path + " was not reserved");
  staged_.emplace_back(path, std::move(contents));
}

std::vector<std::string> OutputSet::commit() {
  std::vector<std::string> temporaries;
  try {
    for (const auto& [path, contents] : staged_) temporaries.push_back(write_temporary(path, contents));
  } catch (...) {
    for (const std::string& t : temporaries) ::unlink(t.c_str());
    throw;
  }
  std::vector<std::string> written;
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    if (::rename(temporaries[i].c_str(), staged_[i].first.c_str()) != 0) {
      const std::string message = fmt::format("{}: cannot move the file into place: {}", staged_[i].first, errno_text());
      for (std::size_t k = i; k < temporaries.size(); ++k) ::unlink(temporaries[k].c_str());
      throw OutputError(message);
    }
    written.push_back(staged_[i].first);
  }
  std::vector<std::string> dirs;
  for (const auto& [path, contents] : staged_) {
    const std::string d = directory_of(path).string();
    if (std::find(dirs.begin(), dirs.end(), d) == dirs.end()) dirs.push_back(d);
  }
  for (const std::string& d : dirs) sync_directory(d);
  staged_.clear();
  return written;
}

void write_file_atomically(const std::string& path, const std::string& contents) {
  OutputSet out;
  out.reserve(path, "output");
  out.stage(path, contents);
  out.commit();
}

}  // namespace cpsm
