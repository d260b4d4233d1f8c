// cmpc-can: the protocol's host tool.
//   cmpc-can dbc [-o FILE] [--base-id N]     write the DBC generated from the table
//   cmpc-can dbc --check FILE [--base-id N]  exit 1 when FILE differs from the generated DBC
//   cmpc-can sample -o LOG [--seed N] [--count N] [--iface NAME]
//                                            a candump log of protocol frames: every signal at its
//                                            limits, then random values (for tests and tools)
//   cmpc-can decode LOG [--base-id N]        decode a candump log, one line per frame: each value at
//                                            its signal's resolution with its unit, states and
//                                            fault bits by name (cmpc_can/signal_format.hpp)
//   cmpc-can monitor (LOG | - | --can IFACE) [--duration S]
//                                            the controller's state, faults and counters, live
//                                            (cmpc_can/monitor.hpp)
//   --period-ms MS (dbc, table, monitor)     the control period the timeouts follow (default 10)
//   cmpc-can table [-o FILE | --check FILE]  the message table as Markdown (hal/protocol/messages.md)
// Exit codes: 0 done, 1 --check mismatch, 2 bad usage or input, 3 output not written.
// Errors are one line on stderr naming the file or option.
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "cmpc_can/candump.hpp"
#include "cmpc_can/dbc.hpp"
#include "cmpc_can/monitor.hpp"
#include "cmpc_can/signal_format.hpp"
#include "cmpc_hal/can_protocol.hpp"

namespace {

using namespace cmpc;

bool write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::out | std::ios::trunc | std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      return false;
    }
    out.close();
    if (out.fail()) {
      std::remove(tmp.c_str());
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return false;
  }
  return true;
}

int emit_or_check(const std::string& text, const std::string& what, const std::string& out, const std::string& check) {
  if (!check.empty()) {
    std::ifstream in(check, std::ios::binary);
    if (!in) {
      std::cerr << "cmpc-can: cannot read " << check << "\n";
      return 2;
    }
    std::ostringstream committed;
    committed << in.rdbuf();
    if (committed.str() != text) {
      std::cerr << "cmpc-can: " << check << " differs from the " << what << " generated from the table; regenerate with "
                << "`cmpc-can " << what << " -o " << check << "`\n";
      return 1;
    }
    std::cout << "cmpc-can: " << check << " matches the table\n";
    return 0;
  }
  if (out.empty()) {
    std::cout << text;
    return std::cout ? 0 : 3;
  }
  if (!write_file_atomically(out, text)) {
    std::cerr << "cmpc-can: cannot write " << out << "\n";
    return 3;
  }
  return 0;
}

// splitmix64 for the sample values (tools may use tools/common, but this keeps the tool standalone
// on the hal side).
std::uint64_t splitmix(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

int run_sample(const std::string& path, std::uint64_t seed, int count, const std::string& iface) {
  if (iface.empty() || iface.size() > can::kMaxIfaceLength || iface.find_first_of(" \t#()") != std::string::npos) {
    std::cerr << "cmpc-can: --iface must be 1.." << can::kMaxIfaceLength << " characters without spaces\n";
    return 2;
  }
  can::CandumpFileWriter w(path);
  if (!w.ok()) {
    std::cerr << "cmpc-can: cannot write " << path << "\n";
    return 3;
  }
  const proto::ProtocolConfig config{};
  proto::SenderCounters counters;
  std::int64_t t = 1000000000;  // 1 s: a visible, non-zero stamp
  std::uint64_t state = seed;
  auto emit = [&](proto::Message m, const double* v) {
    can::CandumpRecord r;
    std::snprintf(r.iface, sizeof r.iface, "%s", iface.c_str());
    r.time_ns = t;
    if (proto::encode(config, m, v, counters.take(m), r.frame) != proto::EncodeStatus::Ok) return false;
    w.write(r);
    t += 1000000;
    return true;
  };
  // Every signal at its limits, the others at their lower limit.
  for (const proto::MessageSpec& m : proto::kMessages) {
    for (std::size_t i = 0; i < m.signal_count; ++i) {
      for (int side = 0; side < 2; ++side) {
        double v[proto::kMaxSignalsPerMessage];
        for (std::size_t k = 0; k < m.signal_count; ++k) v[k] = proto::signal(m.message, k).min();
        v[i] = side == 0 ? proto::signal(m.message, i).min() : proto::signal(m.message, i).max();
        if (!emit(m.message, v)) return 2;
      }
    }
  }
  for (int n = 0; n < count; ++n) {
    const proto::MessageSpec& m = proto::kMessages[splitmix(state) % proto::kMessageCount];
    double v[proto::kMaxSignalsPerMessage];
    for (std::size_t k = 0; k < m.signal_count; ++k) {
      const proto::SignalSpec& s = proto::signal(m.message, k);
      const auto span = static_cast<std::uint64_t>(s.raw_max - s.raw_min) + 1u;
      v[k] = static_cast<double>(s.raw_min + static_cast<std::int64_t>(splitmix(state) % span)) * s.scale + s.offset;
    }
    if (!emit(m.message, v)) return 2;
  }
  if (!w.commit()) {
    std::cerr << "cmpc-can: cannot write " << path << "\n";
    return 3;
  }
  return 0;
}

int run_decode(const proto::ProtocolConfig& config, const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "cmpc-can: cannot read " << path << "\n";
    return 2;
  }
  can::CandumpReader reader(in);
  can::CandumpRecord r;
  std::uint64_t ok = 0;
  std::uint64_t rejected = 0;
  while (reader.next(r)) {
    proto::DecodedFrame d;
    const proto::DecodeStatus st = proto::decode(config, r.frame, d);
    std::printf("%lld.%06lld %s %03X %s", static_cast<long long>(r.time_ns / 1000000000),
                static_cast<long long>((r.time_ns % 1000000000) / 1000), r.iface, static_cast<unsigned>(r.frame.id),
                proto::to_string(st));
    if (st == proto::DecodeStatus::Ok) {
      ++ok;
      const proto::MessageSpec& m = proto::spec(d.message);
      std::printf(" %s Crc=%u AliveCounter=%u", m.name, static_cast<unsigned>(r.frame.data[0]),
                  static_cast<unsigned>(d.counter));
      for (std::size_t i = 0; i < m.signal_count; ++i) {
        const proto::SignalSpec& s = proto::signal(d.message, i);
        // A diagnostics page's Value in the page's own unit (the DBC's Value_<page>).
        const bool page_value = d.message == proto::Message::ControllerDiagnostics && s.multiplexed;
        const std::string v = page_value ? can::format_diagnostic(static_cast<proto::DiagnosticPage>(d.raw[0]),
                                                                  static_cast<std::uint64_t>(d.raw[i]))
                                         : can::format_value(s, d.raw[i], d.value[i]);
        std::printf(" %s=%s", s.name, v.c_str());
      }
    } else {
      ++rejected;
    }
    std::printf("\n");
    std::fflush(stdout);  // live use: `candump -L vcan0 | cmpc-can decode /dev/stdin`
  }
  const can::CandumpCounts& c = reader.counts();
  std::printf("summary: lines %llu frames %llu decoded %llu rejected %llu error_frames %llu fd_frames %llu "
              "malformed %llu too_long %llu\n",
              static_cast<unsigned long long>(c.lines), static_cast<unsigned long long>(c.frames),
              static_cast<unsigned long long>(ok), static_cast<unsigned long long>(rejected),
              static_cast<unsigned long long>(c.error_frames), static_cast<unsigned long long>(c.fd_frames),
              static_cast<unsigned long long>(c.malformed), static_cast<unsigned long long>(c.too_long));
  if (c.first_bad_line != 0) {
    std::cerr << "cmpc-can: " << path << ": line " << c.first_bad_line << " is not a candump -l frame (skipped)\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cmpc-can: the CMPC CAN protocol's DBC, sample logs and decoder"};
  app.require_subcommand(1);
  unsigned base_id = proto::kDefaultBaseId;
  std::string out;
  std::string check;
  auto* dbc = app.add_subcommand("dbc", "write the DBC generated from the protocol table, or --check a file");
  dbc->add_option("-o,--output", out, "output file (default: stdout)");
  dbc->add_option("--check", check, "compare FILE with the generated DBC; exit 1 when they differ");
  dbc->add_option("--base-id", base_id, "base identifier (11-bit)");

  std::string log;
  std::uint64_t seed = 1;
  int count = 200;
  std::string iface = "can0";
  auto* sample = app.add_subcommand("sample", "write a candump log of protocol frames");
  sample->add_option("-o,--output", log, "output log")->required();
  sample->add_option("--seed", seed, "seed of the random values");
  sample->add_option("--count", count, "random frames after the limit frames")->check(CLI::Range(0, 10000000));
  sample->add_option("--iface", iface, "interface name written in the log");

  auto* table = app.add_subcommand("table", "write the message table as Markdown, or --check a file");
  table->add_option("-o,--output", out, "output file (default: stdout)");
  table->add_option("--check", check, "compare FILE with the generated table; exit 1 when they differ");
  table->add_option("--base-id", base_id, "base identifier (11-bit)");

  auto* decode = app.add_subcommand("decode", "decode a candump -l log with the protocol's decoder");
  decode->add_option("LOG", log, "candump -l log")->required();
  decode->add_option("--base-id", base_id, "base identifier (11-bit)");

  can::MonitorOptions mo;
  auto* monitor = app.add_subcommand("monitor", "the controller's state, faults and counters, live");
  monitor->add_option("LOG", mo.log, "candump -L log, - for stdin");
  monitor->add_option("--can", mo.iface, "SocketCAN interface, e.g. can0");
  monitor->add_option("--duration", mo.duration_s, "with --can: seconds (default: until SIGINT)")
      ->check(CLI::Range(0.0, 1e7));
  monitor->add_option("--base-id", base_id, "base identifier (11-bit)");
  double period_ms = static_cast<double>(proto::kDefaultPeriodNs) / 1e6;
  for (CLI::App* sub : {dbc, table, monitor})
    sub->add_option("--period-ms", period_ms, "control period, ms (the timeouts follow it)")->check(CLI::Range(0.001, 60000.0));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "cmpc-can: " << e.what() << " (see --help)\n";
    return 2;
  }
  proto::ProtocolConfig config;
  config.base_id = static_cast<std::uint16_t>(base_id);
  config.period_ns = static_cast<std::int64_t>(period_ms * 1e6 + 0.5);
  if (base_id > 0x7FF || !proto::valid(config)) {
    std::cerr << "cmpc-can: --base-id " << base_id << " leaves the 11-bit range (at most "
              << (0x7FF - proto::kMaxIdOffset) << ")\n";
    return 2;
  }
  if (*dbc || *table) {
    if (!out.empty() && !check.empty()) {
      std::cerr << "cmpc-can: " << (*dbc ? "dbc" : "table") << " takes -o or --check, not both\n";
      return 2;
    }
    return *dbc ? emit_or_check(can::generate_dbc(config), "dbc", out, check)
                : emit_or_check(can::generate_message_table(config), "table", out, check);
  }
  if (*sample) return run_sample(log, seed, count, iface);
  if (*monitor) {
    if (mo.log.empty() == mo.iface.empty()) {
      std::cerr << "cmpc-can: monitor takes a LOG (or -) or --can IFACE, one of them\n";
      return 2;
    }
    return can::run_monitor(config, mo);
  }
  return run_decode(config, log);
}
