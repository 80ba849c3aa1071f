// SPDX-License-Identifier: MIT
// perimeter_fuzz: a seeded, deterministic mutation fuzzer for the targets of
// fuzz_targets.cpp (docs/fuzzing.md), built with the project's compiler so
// that it runs under the sanitizer build (build-asan) of the test suite.
//
//   perimeter_fuzz list
//   perimeter_fuzz TARGET [--runs N] [--seconds S] [--seed K] [--timeout S]
//                         [--max-len BYTES] [--artifacts DIR] [--corpus DIR]...
//   perimeter_fuzz TARGET --replay PATH...      (files or folders)
//
// Fuzzing: every seed runs once, then N mutants (or until S seconds), each
// made from a corpus entry by 1 to 16 random edits (bit flips, bytes,
// interesting numbers, dictionary tokens, deletions, duplications, splices
// with another entry); accepted mutants join the corpus (up to 4096). The
// same seed K and corpus give the same inputs. A finding (sanitizer report,
// crash, abort, an exception other than perimeter::InputError, or, with
// --timeout, an execution longer than S seconds) saves the input to
// DIR/<target>-<hash> (default: the working folder) and exits non-zero.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_targets.hpp"
#include "perimeter/core/error.hpp"

#if defined(__SANITIZE_ADDRESS__)  // gcc's macro in the sanitizer build
#include <sanitizer/common_interface_defs.h>
#define PERIMETER_HAVE_SANITIZER_API 1
// gcc links UBSan's runtime beside ASan's, each with its own death path:
// the death callback below is ASan's only, and a fatal UBSan report ended the
// process without saving the input (found by a long scenario run:
// float-cast-overflow in sample_gamma). abort_on_error makes UBSan end in
// abort(), which on_signal catches and saves; UBSAN_OPTIONS still overrides.
extern "C" const char* __ubsan_default_options() { return "abort_on_error=1:print_stacktrace=1"; }
#endif

namespace {

using perimeter::fuzz::Target;

// The input being executed, for the death paths (signal handlers, the
// sanitizers' death callback, std::terminate): a fixed buffer, written with
// async-signal-safe calls only.
const char* g_target = "";
std::string g_current;
char g_artifact[4096] = {};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

void prepare_artifact_name(const std::string& dir) {
  std::snprintf(g_artifact, sizeof g_artifact, "%s/%s-%016llx", dir.c_str(), g_target,
                static_cast<unsigned long long>(fnv1a(g_current)));
}

// Async-signal-safe: open, write, close.
void save_current(const char* why) {
  if (!g_artifact[0]) return;
  const int fd = ::open(g_artifact, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    std::size_t off = 0;
    while (off < g_current.size()) {
      const ssize_t w = ::write(fd, g_current.data() + off, g_current.size() - off);
      if (w <= 0) break;
      off += static_cast<std::size_t>(w);
    }
    ::close(fd);
  }
  const char* parts[] = {"\nperimeter_fuzz: ", why, ": input saved to ", g_artifact,
                         "\n  (replay: perimeter_fuzz ", g_target, " --replay ", g_artifact,
                         "; keep it in tests/fuzz/regressions/", g_target, "/)\n"};
  for (const char* p : parts) {
    if (::write(2, p, std::strlen(p)) < 0) break;
  }
}

void on_signal(int sig) {
  save_current(sig == SIGALRM ? "timeout" : "crash (signal)");
  ::signal(sig, SIG_DFL);
  if (sig == SIGALRM) ::_exit(3);
  ::raise(sig);
}

void on_sanitizer_death() { save_current("sanitizer report"); }

void on_terminate() {
  save_current("std::terminate (an exception escaped)");
  std::abort();
}

struct Rng {  // splitmix64: the same numbers everywhere
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) { return n ? static_cast<std::size_t>(next() % n) : 0; }
};

const char* const kNumbers[] = {"0",     "-0",      "1",        "-1",        "1e308",       "-1e308",   "1e309",
                                "1e-300", "1e-320", "1e154",    "1.3e154",   "2147483647",  "2147483648",
                                "-2147483649", "4294967296", "9223372036854775808", "1e7", "-1e7", "0.5",
                                "nan",   "inf",     "-inf",     ".nan",      "1e300",       "3",        "0x10"};

void mutate(std::string& s, Rng& rng, const Target& t, const std::vector<std::string>& corpus, std::size_t max_len) {
  const std::size_t edits = 1 + rng.below(std::size_t{1} << rng.below(5));
  for (std::size_t e = 0; e < edits; ++e) {
    const std::size_t pos = rng.below(s.size() + 1);
    switch (rng.below(11)) {
      case 0:  // flip a bit
        if (!s.empty()) s[rng.below(s.size())] ^= static_cast<char>(1u << rng.below(8));
        break;
      case 1:  // a random byte
        if (!s.empty()) s[rng.below(s.size())] = static_cast<char>(rng.below(256));
        break;
      case 2: {  // a structural byte
        static const char special[] = "0123456789-+.e:[]{},\n \t#\"'\\/\0\xff";
        s.insert(pos, 1, special[rng.below(sizeof special - 1)]);
        break;
      }
      case 3:  // delete a range
        if (!s.empty()) s.erase(rng.below(s.size()), 1 + rng.below(std::min<std::size_t>(s.size(), 64)));
        break;
      case 4:  // duplicate a range
        if (!s.empty()) {
          const std::size_t a = rng.below(s.size()), len = 1 + rng.below(std::min<std::size_t>(s.size() - a, 128));
          s.insert(pos, s.substr(a, len));
        }
        break;
      case 5:
      case 6:  // a dictionary token
        if (!t.dictionary.empty()) s.insert(pos, t.dictionary[rng.below(t.dictionary.size())]);
        break;
      case 7: {  // replace the number at a random position by an interesting one
        std::size_t a = rng.below(s.size() + 1);
        while (a < s.size() && !(std::isdigit(static_cast<unsigned char>(s[a])))) ++a;
        std::size_t b = a;
        while (b < s.size() && (std::isdigit(static_cast<unsigned char>(s[b])) || s[b] == '.' || s[b] == 'e' ||
                                s[b] == '-' || s[b] == '+'))
          ++b;
        s.replace(std::min(a, s.size()), b - std::min(a, s.size()), kNumbers[rng.below(std::size(kNumbers))]);
        break;
      }
      case 8: {  // an interesting 8-byte word (binary formats)
        static const std::uint64_t words[] = {0,
                                              1,
                                              0x80000000ull,
                                              0xFFFFFFFFull,
                                              0xFFFFFFFFFFFFFFFFull,
                                              0x7FEFFFFFFFFFFFFFull /* DBL_MAX */,
                                              0xFFEFFFFFFFFFFFFFull /* -DBL_MAX */,
                                              0x7FF8000000000000ull /* NaN */,
                                              0x7FF0000000000000ull /* inf */,
                                              0x3FE0000000000000ull /* 0.5 */,
                                              0x7E37E43C8800759Cull /* 1e300 */};
        if (s.size() >= 8) {
          const std::uint64_t w = words[rng.below(std::size(words))];
          const std::size_t at = rng.below(2) ? rng.below(s.size() - 7) : (rng.below(s.size() / 4 + 1) * 4) % (s.size() - 7);
          std::memcpy(s.data() + at, &w, 8);
        }
        break;
      }
      case 9: {  // splice: our head, another entry's tail
        const std::string& o = corpus[rng.below(corpus.size())];
        if (!o.empty()) s = s.substr(0, pos) + o.substr(rng.below(o.size()));
        break;
      }
      default:  // swap two bytes
        if (s.size() >= 2) std::swap(s[rng.below(s.size())], s[rng.below(s.size())]);
        break;
    }
    if (s.size() > max_len) s.resize(max_len);
  }
}

bool read_file(const std::filesystem::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  out = ss.str();
  return true;
}

// The files of a folder in name order (so that runs are reproducible).
std::vector<std::filesystem::path> files_in(const std::filesystem::path& p) {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  if (std::filesystem::is_directory(p, ec)) {
    for (const auto& e : std::filesystem::directory_iterator(p, ec)) {
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') out.push_back(e.path());
    }
  } else if (std::filesystem::is_regular_file(p, ec)) {
    out.push_back(p);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A seed glob of Target::seeds: "dir/" (every file), "dir/*.ext" or a file.
std::vector<std::filesystem::path> seed_files(const std::string& glob) {
  const std::filesystem::path g = std::filesystem::path(PERIMETER_SOURCE_DIR) / glob;
  const std::string name = g.filename().string();
  if (name.empty()) return files_in(g.parent_path());
  if (name.rfind("*.", 0) == 0) {
    std::vector<std::filesystem::path> out;
    for (const auto& f : files_in(g.parent_path())) {
      if (f.extension() == name.substr(1)) out.push_back(f);
    }
    return out;
  }
  return files_in(g);
}

// Runs one input; a non-InputError exception is a finding.
bool execute(const Target& t, const std::string& input) {
  g_current = input;
  try {
    return t.run(reinterpret_cast<const std::uint8_t*>(g_current.data()), g_current.size());
  } catch (const perimeter::InputError&) {
    return false;  // a target that lets one through: still a refusal
  } catch (const std::exception& e) {
    std::fprintf(stderr, "perimeter_fuzz %s: unexpected exception: %s\n", t.name, e.what());
    save_current("unexpected exception");
    std::exit(1);
  } catch (...) {
    std::fprintf(stderr, "perimeter_fuzz %s: unexpected non-standard exception\n", t.name);
    save_current("unexpected exception");
    std::exit(1);
  }
}

int usage() {
  std::fprintf(stderr,
               "usage: perimeter_fuzz list\n"
               "       perimeter_fuzz TARGET [--runs N] [--seconds S] [--seed K] [--timeout S] [--max-len BYTES]\n"
               "                             [--artifacts DIR] [--corpus DIR]...\n"
               "       perimeter_fuzz TARGET --replay PATH...\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string name = argv[1];
  if (name == "list") {
    for (const auto& t : perimeter::fuzz::targets()) std::printf("%s\n", t.name);
    return 0;
  }
  const Target* target = nullptr;
  for (const auto& t : perimeter::fuzz::targets()) {
    if (name == t.name) target = &t;
  }
  if (!target) {
    std::fprintf(stderr, "perimeter_fuzz: unknown target '%s' (see perimeter_fuzz list)\n", name.c_str());
    return 2;
  }
  g_target = target->name;
  std::uint64_t runs = 10000, seed = 1;
  double seconds = 0, timeout = 0;
  std::size_t max_len = 65536;
  std::string artifacts = ".";
  std::vector<std::string> corpus_dirs, replay;
  bool replaying = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "perimeter_fuzz: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--runs") runs = std::stoull(value());
      else if (a == "--seconds") seconds = std::stod(value());
      else if (a == "--seed") seed = std::stoull(value());
      else if (a == "--timeout") timeout = std::stod(value());
      else if (a == "--max-len") max_len = std::stoull(value());
      else if (a == "--artifacts") artifacts = value();
      else if (a == "--corpus") corpus_dirs.push_back(value());
      else if (a == "--replay") replaying = true;
      else if (replaying) replay.push_back(a);
      else return usage();
    } catch (const std::exception&) {
      std::fprintf(stderr, "perimeter_fuzz: %s: expected a number\n", a.c_str());
      return 2;
    }
  }
  for (const int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM}) ::signal(sig, on_signal);
  std::set_terminate(on_terminate);
#ifdef PERIMETER_HAVE_SANITIZER_API
  __sanitizer_set_death_callback(on_sanitizer_death);
#endif
  auto arm = [&] {
    prepare_artifact_name(artifacts);
    if (timeout > 0) ::alarm(static_cast<unsigned>(std::max(1.0, timeout)));
  };

  if (replaying) {
    std::size_t n = 0, accepted = 0;
    for (const auto& p : replay) {
      for (const auto& f : files_in(p)) {
        std::string input;
        if (!read_file(f, input)) continue;
        g_current = input;
        arm();
        std::fprintf(stderr, "perimeter_fuzz %s: %s\n", target->name, f.c_str());
        accepted += execute(*target, input);
        ++n;
      }
    }
    std::printf("perimeter_fuzz %s: replayed %zu input(s), %zu accepted, no finding\n", target->name, n, accepted);
    return 0;
  }

  std::vector<std::string> corpus;
  for (const auto& g : target->seeds) {
    for (const auto& f : seed_files(g)) {
      std::string s;
      if (read_file(f, s)) corpus.push_back(s.substr(0, max_len));
    }
  }
  for (const auto& d : corpus_dirs) {
    for (const auto& f : files_in(d)) {
      std::string s;
      if (read_file(f, s)) corpus.push_back(s.substr(0, max_len));
    }
  }
  if (corpus.empty()) corpus.push_back("");
  const std::size_t seeds = corpus.size();
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  std::size_t accepted = 0;
  for (std::size_t k = 0; k < seeds; ++k) {
    g_current = corpus[k];
    arm();
    accepted += execute(*target, corpus[k]);
  }
  Rng rng{seed};
  std::uint64_t done = 0;
  std::size_t replace_at = seeds;
  std::string input;
  for (; done < runs; ++done) {
    if (seconds > 0 && (done & 63) == 0 && elapsed() > seconds) break;
    input = corpus[rng.below(corpus.size())];
    mutate(input, rng, *target, corpus, max_len);
    g_current = input;
    arm();
    const bool ok = execute(*target, input);
    accepted += ok;
    // A long run says where it is (stderr, every 10^5 mutants), so that a
    // run stopped early still has a figure.
    if ((done + 1) % 100000 == 0) {
      std::fprintf(stderr, "perimeter_fuzz %s: %llu mutants in %.0f s, %zu accepted, no finding so far\n", target->name,
                   static_cast<unsigned long long>(done + 1), elapsed(), accepted);
    }
    if (ok) {  // keep accepted mutants: the next ones start from valid inputs
      if (corpus.size() < 4096) {
        corpus.push_back(input);
      } else {
        corpus[replace_at] = input;
        replace_at = replace_at + 1 < corpus.size() ? replace_at + 1 : seeds;
      }
    }
  }
  if (timeout > 0) ::alarm(0);
  const double t = elapsed();
  std::printf("perimeter_fuzz %s: %zu seeds + %llu mutants in %.1f s (%.0f exec/s), %zu accepted, corpus %zu, "
              "seed %llu: no finding\n",
              target->name, seeds, static_cast<unsigned long long>(done), t,
              static_cast<double>(seeds + done) / std::max(t, 1e-9), accepted, corpus.size(),
              static_cast<unsigned long long>(seed));
  return 0;
}
