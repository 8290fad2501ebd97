#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "commands.h"

namespace seamgen::cli {

namespace fs = std::filesystem;

namespace {

struct FileId {
  dev_t dev = 0;
  ino_t ino = 0;
  bool operator==(const FileId& o) const { return dev == o.dev && ino == o.ino; }
};

// The identity of the file `path` names (symbolic links followed), if it exists.
bool file_id(const std::string& path, FileId* id) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  *id = {st.st_dev, st.st_ino};
  return true;
}

// The normalised absolute path, symbolic links followed even where they
// dangle (an output through a link to a file not yet written); empty when
// it cannot be formed.
fs::path resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) return {};
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path t = fs::read_symlink(p, ec);
    if (ec) return {};
    p = t.is_absolute() ? t : p.parent_path() / t;
  }
  p = fs::weakly_canonical(p, ec);
  return ec ? fs::path() : p;
}

// Same-file test by identity where both exist, else by the normalised path
// (symbolic links of the existing prefix resolved).
bool same_file(const std::string& a, const std::string& b) {
  FileId ia, ib;
  const bool ea = file_id(a, &ia), eb = file_id(b, &ib);
  if (ea && eb) return ia == ib;
  if (ea != eb) return false;
  const fs::path ca = resolved(a), cb = resolved(b);
  return !ca.empty() && ca == cb;
}

bool is_stream(const std::string& path) { return path == "-"; }

}  // namespace

void check_outputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (size_t i = 0; i < outputs.size(); ++i) {
    const NamedPath& o = outputs[i];
    if (o.path.empty() || is_stream(o.path)) continue;
    for (const NamedPath& in : inputs)
      if (!in.path.empty() && same_file(o.path, in.path))
        throw std::runtime_error(o.path + ": " + o.what + " names the " + in.what + " " + in.path +
                                 "; refusing to overwrite an input");
    for (size_t k = 0; k < i; ++k)
      if (!outputs[k].path.empty() && !is_stream(outputs[k].path) && same_file(o.path, outputs[k].path))
        throw std::runtime_error(o.path + ": named by both " + outputs[k].what + " and " + o.what +
                                 "; give each output its own file");
  }
}

void FileSet::add(const std::string& path) {
  FileId id;
  if (file_id(path, &id)) ids_.insert({static_cast<unsigned long long>(id.dev), static_cast<unsigned long long>(id.ino)});
}

bool FileSet::contains(const std::string& path) const {
  FileId id;
  return file_id(path, &id) &&
         ids_.count({static_cast<unsigned long long>(id.dev), static_cast<unsigned long long>(id.ino)}) > 0;
}

void write_output(const std::string& path, const std::string& text) {
  if (is_stream(path)) {
    std::cout << text;
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("stdout: write failed (disk full or closed?)");
    return;
  }
  const fs::path given(path);
  std::error_code ec;
  if (fs::is_directory(given, ec)) throw std::runtime_error(path + ": is a directory");
  // A symbolic link is kept: the file it names is replaced. A character
  // device or a FIFO (/dev/null, /dev/stdout, a pipe) is written through,
  // never replaced by a regular file.
  fs::path target = given;
  if (fs::is_symlink(fs::symlink_status(given, ec))) {
    target = resolved(path);
    if (target.empty()) throw std::runtime_error(path + ": cannot resolve the symbolic link");
  }
  const fs::file_status st = fs::status(target, ec);
  if (fs::exists(st) && !fs::is_regular_file(st)) {
    if (fs::is_directory(st)) throw std::runtime_error(path + ": is a directory");
    std::ofstream out(target, std::ios::binary);
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed");
    return;
  }
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(path + ": folder " + dir.string() + " does not exist");
  // A short temporary name (a legal output name can be NAME_MAX long).
  static std::atomic<unsigned> counter{0};
  const fs::path tmp = dir / (".sgtmp" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write to " + dir.string());
    out << text;
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp, ec);
      throw std::runtime_error(path + ": write failed (disk full?)");
    }
  }
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw std::runtime_error(path + ": cannot replace file (" + ec.message() + ")");
  }
}

}  // namespace seamgen::cli
