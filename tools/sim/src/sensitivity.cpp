#include "cmpc_sim/sensitivity.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "cmpc_tools/text.hpp"

namespace cmpc::sim {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

const char* region_name(InitRegion r) { return r == InitRegion::Hull ? "hull" : "moving"; }

std::string num(double v, const char* fmt = "%.10g") { return cmpc::tools::format_number(v, fmt); }

struct Search {
  MarginKind kind;
  Axis axis;
  ControllerKind controller;
};
constexpr Search kSearches[] = {
    {MarginKind::Amplitude, Axis::X, ControllerKind::Contingency}, {MarginKind::Amplitude, Axis::X, ControllerKind::Regular},
    {MarginKind::Amplitude, Axis::Y, ControllerKind::Contingency}, {MarginKind::Amplitude, Axis::Y, ControllerKind::Regular},
    {MarginKind::Frequency, Axis::X, ControllerKind::Contingency}, {MarginKind::Frequency, Axis::X, ControllerKind::Regular},
    {MarginKind::Frequency, Axis::Y, ControllerKind::Contingency}, {MarginKind::Frequency, Axis::Y, ControllerKind::Regular}};

SimConfig variant_config(const SimConfig& base, const SensitivityVariant& v) {
  SimConfig c = base;
  c.gait.T_init = v.T_init;
  c.gait.init_region = v.region;
  c.tail = v.tail;
  c.scenario.margin.start = v.offset;
  return c;
}

SensitivityCell run_cell(const SimConfig& base, int steps, const SensitivityVariant& v, const Search& s) {
  MarginJob job{"paper", steps, v.tail, s.kind, s.axis, s.controller};
  const MarginJobResult r = run_margin_job(variant_config(base, v), job);
  SensitivityCell c;
  c.variant = v;
  c.kind = s.kind;
  c.axis = s.axis;
  c.controller = s.controller;
  c.grid = r.grid;
  c.result = r.result;
  return c;
}

bool same(double a, double b) { return std::fabs(a - b) < 1e-9; }
}  // namespace

double SensitivityCell::value() const {
  if (result.margin) return *result.margin;
  if (result.no_failure_in_grid()) return grid.value(grid.count - 1);
  return 0.0;
}

SensitivityRun run_sensitivity(const SimConfig& base, const SensitivityOptions& o, std::FILE* progress) {
  if (o.t_init.empty() || o.offsets.empty() || o.regions.empty() || o.tails.empty())
    throw std::runtime_error("sensitivity: every grid needs at least one value");
  SensitivityRun run;
  run.steps = base.margins.paper_steps;
  run.workers = o.workers > 0 ? o.workers : base.margins.workers;
  // The config's own T_init and offset join the grids, so that the baseline and the
  // one-choice-at-a-time ranges exist.
  std::vector<double> t_inits = o.t_init, offsets = o.offsets;
  for (auto [grid, v] : {std::pair{&t_inits, base.gait.T_init}, std::pair{&offsets, base.scenario.margin.start}}) {
    if (std::none_of(grid->begin(), grid->end(), [&](double g) { return same(g, v); })) grid->push_back(v);
    std::sort(grid->begin(), grid->end());
  }
  std::vector<SensitivityVariant> variants;
  for (TailMode tail : o.tails)
    for (InitRegion region : o.regions)
      for (double t_init : t_inits)
        for (double offset : offsets) variants.push_back({t_init, region, tail, offset});
  run.variants = static_cast<int>(variants.size());
  const int per = static_cast<int>(std::size(kSearches));
  const int total = run.variants * per;

  // Cost up front: the baseline variant (the config's own choices) is timed on its own first; the
  // estimate scales it by the run length of each variant (T_init + steps (T_ss + T_ds)).
  const auto t0 = Clock::now();
  const SensitivityVariant ref{base.gait.T_init, base.gait.init_region, base.tail, base.scenario.margin.start};
  std::vector<SensitivityCell> ref_cells(static_cast<std::size_t>(per));
  parallel_for(per, run.workers, [&](int i) {
    ref_cells[static_cast<std::size_t>(i)] = run_cell(base, run.steps, ref, kSearches[i]);
  });
  const double ref_seconds = seconds_since(t0);
  const double walk = static_cast<double>(run.steps) * (base.gait.T_ss + base.gait.T_ds);
  double scale = 0.0;
  for (const auto& v : variants) scale += (v.T_init + walk) / (ref.T_init + walk);
  run.estimated_seconds = ref_seconds * scale;
  if (progress) {
    std::fprintf(progress,
                 "sensitivity: %d variants (T_init %zu x init_region %zu x tail %zu x start offset %zu) x %d searches "
                 "= %d margin searches, protocol paper (steps = %d), %d workers\n"
                 "sensitivity: estimated cost ~%.0f s (the baseline variant took %.1f s; scaled by run length)\n",
                 run.variants, t_inits.size(), o.regions.size(), o.tails.size(), offsets.size(), per, total,
                 run.steps, run.workers, run.estimated_seconds, ref_seconds);
    std::fflush(progress);
  }

  run.cells.resize(static_cast<std::size_t>(total));
  Progress bar(progress, "sensitivity", total);
  // Longest runs first, so that the two workers finish together.
  std::vector<int> order(static_cast<std::size_t>(total));
  for (int i = 0; i < total; ++i) order[static_cast<std::size_t>(i)] = i;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return variants[static_cast<std::size_t>(a / per)].T_init > variants[static_cast<std::size_t>(b / per)].T_init;
  });
  parallel_for(total, run.workers, [&](int k) {
    const int i = order[static_cast<std::size_t>(k)];
    const SensitivityVariant& v = variants[static_cast<std::size_t>(i / per)];
    SensitivityCell& cell = run.cells[static_cast<std::size_t>(i)];
    cell = run_cell(base, run.steps, v, kSearches[i % per]);
    bar.advance(cell.result.runs);
  });
  run.seconds = seconds_since(t0);
  for (const auto& c : run.cells) run.runs += c.result.runs;
  for (const auto& c : ref_cells) run.runs += c.result.runs;
  return run;
}

void write_sensitivity_csv(const std::string& path, const SensitivityRun& run) {
  std::ostringstream f;
  f << "# cmpc-sim sensitivity: steps=" << run.steps << " variants=" << run.variants << " runs=" << run.runs
    << " seconds=" << num(run.seconds, "%.1f") << " estimated_seconds=" << num(run.estimated_seconds, "%.1f")
    << " workers=" << run.workers << "\n";
  f << "T_init,init_region,tail,start_offset,kind,axis,controller,margin,first_fail,first_fail_time,runs\n";
  for (const auto& c : run.cells) {
    const auto& s = c.result;
    f << num(c.variant.T_init) << ',' << region_name(c.variant.region) << ',' << to_string(c.variant.tail) << ','
      << num(c.variant.offset) << ',' << to_string(c.kind) << ',' << axis_name(c.axis) << ','
      << to_string(c.controller) << ',' << (s.margin ? num(*s.margin) : "") << ','
      << (s.first_fail ? num(*s.first_fail) : "") << ',' << (s.first_fail ? num(s.first_fail_time) : "") << ','
      << s.runs << '\n';
  }
  cmpc::tools::write_file_atomically(path, f.str());
}

SensitivityRun read_sensitivity_csv(const std::string& path, const MarginsConfig& m) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  SensitivityRun run;
  std::string line;
  int line_no = 0;
  auto bad = [&](const std::string& why) {
    return std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
  };
  while (std::getline(f, line)) {
    ++line_no;
    if (line.empty()) continue;
    if (line[0] == '#') {
      std::istringstream h(line.substr(1));
      std::string tok;
      while (h >> tok) {
        const auto eq = tok.find('=');
        if (eq == std::string::npos) continue;
        const std::string k = tok.substr(0, eq), v = tok.substr(eq + 1);
        if (k == "steps") run.steps = std::stoi(v);
        if (k == "variants") run.variants = std::stoi(v);
        if (k == "runs") run.runs = std::stol(v);
        if (k == "seconds") run.seconds = std::stod(v);
        if (k == "estimated_seconds") run.estimated_seconds = std::stod(v);
        if (k == "workers") run.workers = std::stoi(v);
      }
      continue;
    }
    if (line.rfind("T_init,", 0) == 0) continue;
    std::vector<std::string> col;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) col.push_back(item);
    if (line.back() == ',') col.emplace_back();
    if (col.size() != 11) throw bad("expected 11 columns, got " + std::to_string(col.size()));
    SensitivityCell c;
    try {
      c.variant.T_init = std::stod(col[0]);
      c.variant.offset = std::stod(col[3]);
      if (!col[7].empty()) c.result.margin = std::stod(col[7]);
      if (!col[8].empty()) c.result.first_fail = std::stod(col[8]);
      if (!col[9].empty()) c.result.first_fail_time = std::stod(col[9]);
      c.result.runs = std::stoi(col[10]);
    } catch (const std::exception&) {
      throw bad("not a number");
    }
    if (col[1] != "hull" && col[1] != "moving") throw bad("init_region: " + col[1]);
    c.variant.region = col[1] == "hull" ? InitRegion::Hull : InitRegion::Moving;
    if (col[2] != "hold" && col[2] != "truncated") throw bad("tail: " + col[2]);
    c.variant.tail = col[2] == "hold" ? TailMode::Hold : TailMode::Truncated;
    if (col[4] != "amplitude" && col[4] != "frequency") throw bad("kind: " + col[4]);
    c.kind = col[4] == "amplitude" ? MarginKind::Amplitude : MarginKind::Frequency;
    if (col[5] != "x" && col[5] != "y") throw bad("axis: " + col[5]);
    c.axis = col[5] == "x" ? Axis::X : Axis::Y;
    if (!parse_controller_id(col[6], c.controller)) throw bad("controller: " + col[6]);
    c.grid = c.kind == MarginKind::Amplitude ? MarginGrid::from_range(m.amplitude_start, m.amplitude_step, m.amplitude_max, "margins.amplitude_step")
                                             : MarginGrid::from_range(m.frequency_start, m.frequency_step, m.frequency_max, "margins.frequency_step");
    run.cells.push_back(c);
  }
  if (run.cells.empty()) throw std::runtime_error(path + ": no results");
  return run;
}

namespace {
struct Range {
  double lo = 0.0, hi = 0.0;
  int count = 0;
  void add(double v) {
    if (count == 0 || v < lo) lo = v;
    if (count == 0 || v > hi) hi = v;
    ++count;
  }
  std::string text() const {
    if (count == 0) return "-";
    if (same(lo, hi)) return num(lo, "%.3g");
    return num(lo, "%.3g") + " - " + num(hi, "%.3g");
  }
};
}  // namespace

std::string sensitivity_markdown(const SensitivityRun& run, double baseline_t_init, const std::string& figure) {
  std::ostringstream md;
  md << "Table II (protocol paper, steps = " << run.steps
     << ") recomputed for every combination of the initial double stance `gait.T_init`, `gait.init_region`, "
        "the tail and the start offset of the margin disturbance (`scenario.margin_start`: x_s = A sin(2 pi f "
        "(t - t0)) from t0, zero before; the bounds +-A (2 pi f)^2 are known from t = 0). "
     << run.variants << " variants, " << run.runs << " closed-loop runs, " << num(run.seconds, "%.1f") << " s on "
     << run.workers << " worker threads (estimated up front: " << num(run.estimated_seconds, "%.0f")
     << " s). A margin of 0 means the first grid value already fails.\n\n";
  md << "Each column is the range a cell spans when only the named choices vary, the others at the baseline (T_init = "
     << num(baseline_t_init, "%.3g")
     << " s, hull, start offset 0, the row's tail). *all* spans every variant of that tail; the last column says "
        "whether the paper's value lies inside the range over all variants of both tails.\n\n";
  md << "| cell | tail | paper | baseline | T_init only | offset only | T_init x offset | init_region moving | all "
        "| paper in range (both tails) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  int reachable = 0, cells = 0;
  for (const auto& s : kSearches) {
    const double paper = paper_table2(s.kind, s.axis, s.controller);
    Range both;
    for (const auto& c : run.cells)
      if (c.kind == s.kind && c.axis == s.axis && c.controller == s.controller) both.add(c.value());
    const bool inside = both.count > 0 && paper >= both.lo - 1e-9 && paper <= both.hi + 1e-9;
    ++cells;
    reachable += inside ? 1 : 0;
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated}) {
      Range base, t_only, o_only, t_o, moving, all;
      for (const auto& c : run.cells) {
        if (c.kind != s.kind || c.axis != s.axis || c.controller != s.controller || c.variant.tail != tail) continue;
        const double v = c.value();
        const bool hull = c.variant.region == InitRegion::Hull;
        const bool t_base = same(c.variant.T_init, baseline_t_init), o_base = same(c.variant.offset, 0.0);
        all.add(v);
        if (!hull) {
          moving.add(v);
          continue;
        }
        t_o.add(v);
        if (o_base) t_only.add(v);
        if (t_base) o_only.add(v);
        if (t_base && o_base) base.add(v);
      }
      if (all.count == 0) continue;
      md << "| " << to_string(s.kind) << " " << axis_name(s.axis) << " " << to_string(s.controller) << " | "
         << to_string(tail) << " | " << num(paper, "%.3g") << " | " << base.text() << " | " << t_only.text() << " | "
         << o_only.text() << " | " << t_o.text() << " | " << moving.text() << " | " << all.text() << " | "
         << (tail == TailMode::Hold ? (inside ? "yes" : "**no**") : "") << " |\n";
    }
  }
  md << "\nThe paper's value lies inside the range for " << reachable << " of " << cells << " cells.\n\n";
  // Which single choice moves each cell most, from the baseline (hull, offset 0, tail hold).
  md << "Largest single-choice move of each cell from the baseline (tail hold unless the tail is the choice; "
        "*non-monotonic* when the margin both rises and falls along the T_init grid):\n\n";
  for (const auto& s : kSearches) {
    Range t_only, o_only, tail, region;
    std::vector<std::pair<double, double>> series;  // (T_init, margin)
    for (const auto& c : run.cells) {
      if (c.kind != s.kind || c.axis != s.axis || c.controller != s.controller) continue;
      const bool hull = c.variant.region == InitRegion::Hull, hold = c.variant.tail == TailMode::Hold;
      const bool t_base = same(c.variant.T_init, baseline_t_init), o_base = same(c.variant.offset, 0.0);
      if (hull && hold && o_base) {
        t_only.add(c.value());
        series.emplace_back(c.variant.T_init, c.value());
      }
      if (hull && hold && t_base) o_only.add(c.value());
      if (hull && t_base && o_base) tail.add(c.value());
      if (hold && t_base && o_base) region.add(c.value());
    }
    std::sort(series.begin(), series.end());
    bool up = false, down = false;
    for (std::size_t i = 1; i < series.size(); ++i) {
      up = up || series[i].second > series[i - 1].second + 1e-12;
      down = down || series[i].second < series[i - 1].second - 1e-12;
    }
    const std::pair<const char*, const Range*> movers[] = {
        {"T_init", &t_only}, {"start offset", &o_only}, {"tail", &tail}, {"init_region", &region}};
    const auto* best = &movers[0];
    for (const auto& m : movers)
      if (m.second->count > 0 && m.second->hi - m.second->lo > best->second->hi - best->second->lo) best = &m;
    md << "- " << to_string(s.kind) << " " << axis_name(s.axis) << " " << to_string(s.controller) << ": "
       << best->first << " (" << best->second->text() << "); T_init alone " << t_only.text()
       << (up && down ? ", non-monotonic" : "") << ", offset alone " << o_only.text() << ".\n";
  }
  md << "\n![sensitivity](" << figure << ")\n\n";
  return md.str();
}

}  // namespace cmpc::sim
