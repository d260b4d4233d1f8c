// The host mains' command-line boilerplate in one place: parse the options, or print ONE line and
// exit 2 (--help and its kin print and exit 0); load a configuration, or print "name: what" and
// exit 2. Every tool's usage and configuration errors then look alike and exit alike.
#pragma once
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <string>

namespace cmpc::tools {

inline constexpr int kExitUsage = 2;  // every host tool: a bad option, configuration or input

// Parses argv into `app`. Returns -1 to go on, else the exit code after one line on stderr:
// `prefix` + CLI11's message (newlines folded) + `suffix`.
inline int parse_or_exit(CLI::App& app, int argc, char** argv, const std::string& prefix,
                         const std::string& suffix = std::string()) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::string what = e.what();
    for (char& ch : what)
      if (ch == '\n') ch = ' ';
    std::fprintf(stderr, "%s%s%s\n", prefix.c_str(), what.c_str(), suffix.c_str());
    return kExitUsage;
  }
  return -1;
}

// out = load(); an exception (a configuration error naming its key or file) becomes one line
// "name: what" and kExitUsage. Returns -1 when loaded.
template <typename T, typename Load>
int load_or_exit(T& out, Load load, const char* name) {
  try {
    out = load();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return kExitUsage;
  }
  return -1;
}

}  // namespace cmpc::tools
