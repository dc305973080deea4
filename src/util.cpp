#include "breakout/util.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <dirent.h>

namespace breakout {

double WallTime() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

void StageClock::add(const std::string& stage, double seconds) {
  for (auto& s : stages_)
    if (s.first == stage) {
      s.second += seconds;
      return;
    }
  stages_.emplace_back(stage, seconds);
}

std::string FormatReal(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  char buf[64];
  for (int prec = 6; prec <= 17; ++prec) {  // shortest form that reads back exactly
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string Json::quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

static std::string JsonNumber(double v) {
  // JSON has no NaN/Inf: write null so that every reader accepts the file.
  if (!std::isfinite(v)) return "null";
  return FormatReal(v);
}

Json& Json::set(const std::string& key, double value) {
  items_.emplace_back(key, JsonNumber(value));
  return *this;
}
Json& Json::set(const std::string& key, long value) {
  items_.emplace_back(key, std::to_string(value));
  return *this;
}
Json& Json::set(const std::string& key, bool value) {
  items_.emplace_back(key, value ? "true" : "false");
  return *this;
}
Json& Json::set(const std::string& key, const std::string& value) {
  items_.emplace_back(key, quote(value));
  return *this;
}
Json& Json::set(const std::string& key, const Json& object) {
  items_.emplace_back(key, object.str(-1));  // encoded now; re-indented in str()
  return *this;
}
Json& Json::set(const std::string& key, const std::vector<double>& values) {
  std::string s = "[";
  for (size_t i = 0; i < values.size(); ++i) s += (i ? ", " : "") + JsonNumber(values[i]);
  items_.emplace_back(key, s + "]");
  return *this;
}

// indent < 0: compact encoding for nesting; otherwise pretty-printed with two spaces per level.
std::string Json::str(int indent) const {
  if (indent < 0) {
    std::string s = "{";
    for (size_t i = 0; i < items_.size(); ++i)
      s += (i ? ",\n" : "\n") + quote(items_[i].first) + ": " + items_[i].second;
    return s + "\n}";
  }
  // Re-indent: every line of nested objects is shifted by its depth.
  std::string compact = str(-1), out;
  int depth = 0;
  bool inString = false;
  for (size_t i = 0; i < compact.size(); ++i) {
    char c = compact[i];
    if (c == '"' && (i == 0 || compact[i - 1] != '\\')) inString = !inString;
    if (!inString && c == '}') --depth;
    if (c == '\n') {
      out += '\n';
      int d = depth;
      if (!inString && i + 1 < compact.size() && compact[i + 1] == '}') --d;
      out.append(2 * (d + indent), ' ');
      continue;
    }
    if (!inString && c == '{') ++depth;
    out += c;
  }
  return out;
}

bool FileExists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

bool RegularFileExists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

std::string FileExtension(const std::string& path) {
  auto slash = path.find_last_of('/');
  auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::string BaseName(const std::string& path) {
  auto slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  auto dot = name.find_last_of('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

int MakeDirs(const std::string& path) {
  if (path.empty()) return 0;
  std::string partial;
  for (const auto& part : SplitString(path, '/')) {
    partial += part;
    if (!partial.empty() && !FileExists(partial) && mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST)
      return -1;
    partial += '/';
  }
  return 0;
}

int RemoveTree(const std::string& path) {
  struct stat st;
  if (lstat(path.c_str(), &st) != 0) return 0;
  if (S_ISDIR(st.st_mode)) {
    if (DIR* d = opendir(path.c_str())) {
      while (dirent* e = readdir(d)) {
        if (!std::strcmp(e->d_name, ".") || !std::strcmp(e->d_name, "..")) continue;
        RemoveTree(path + "/" + e->d_name);
      }
      closedir(d);
    }
    return rmdir(path.c_str());
  }
  return unlink(path.c_str());
}

std::vector<std::string> SplitString(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

PetscErrorCode WriteTextFileAtomic(const std::string& path, const std::string& text) {
  PetscFunctionBeginUser;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp);
    PetscCheck(f.good(), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "cannot write %s", tmp.c_str());
    f << text;
    f.close();
    PetscCheck(!f.fail(), PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "write to %s failed", tmp.c_str());
  }
  PetscCheck(std::rename(tmp.c_str(), path.c_str()) == 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE,
             "cannot rename %s to %s: %s", tmp.c_str(), path.c_str(), std::strerror(errno));
  PetscFunctionReturn(0);
}

PetscErrorCode BroadcastString(MPI_Comm comm, std::string& text) {
  PetscFunctionBeginUser;
  int n = static_cast<int>(text.size());
  PetscCallMPI(MPI_Bcast(&n, 1, MPI_INT, 0, comm));
  text.resize(n);
  if (n) PetscCallMPI(MPI_Bcast(text.data(), n, MPI_CHAR, 0, comm));
  PetscFunctionReturn(0);
}

void QuietHwlocGlProbe() { setenv("HWLOC_COMPONENTS", "-gl", 0); }

PetscErrorCode OptionsInForce(std::vector<std::pair<std::string, std::string>>& options) {
  PetscFunctionBeginUser;
  options.clear();
  char* all = nullptr;
  PetscCall(PetscOptionsGetAll(nullptr, &all));
  std::istringstream in(all ? all : "");
  std::string tok;
  // A token is a name when it starts with '-' followed by a letter (so "-1e6" is a value).
  auto isName = [](const std::string& t) { return t.size() > 1 && t[0] == '-' && std::isalpha(static_cast<unsigned char>(t[1])); };
  while (in >> tok) {
    if (isName(tok)) {
      options.emplace_back(tok.substr(1), "");
    } else if (!options.empty()) {
      auto& v = options.back().second;
      v += (v.empty() ? "" : " ") + tok;
    }
  }
  PetscCall(PetscFree(all));
  PetscFunctionReturn(0);
}

}  // namespace breakout

#include "breakout/logging.hpp"

namespace breakout {

const LogEvents& Events() {
  static LogEvents events = [] {
    LogEvents e{};
    PetscClassId id;
    PetscClassIdRegister("breakout", &id);
    PetscLogEventRegister("BrkGmsh", id, &e.gmsh);
    PetscLogEventRegister("BrkMeshLoad", id, &e.meshLoad);
    PetscLogEventRegister("BrkPermeability", id, &e.permeability);
    PetscLogEventRegister("BrkDarcyAssemble", id, &e.darcyAssemble);
    PetscLogEventRegister("BrkDarcyFluxes", id, &e.darcyFluxes);
    PetscLogEventRegister("BrkWriteFields", id, &e.writeFields);
    PetscLogEventRegister("BrkWriteProfile", id, &e.writeProfile);
    return e;
  }();
  return events;
}

}  // namespace breakout
