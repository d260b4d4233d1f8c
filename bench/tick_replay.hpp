// Replays a closed-loop run recorded by `cmpc-sim run` (its per-axis CSV: t, axis, controller, com,
// com_vel, surface_acc, ...; doubles written exactly, %.17g) through a fresh AxisControllerT, one
// tick() per row: the flight code path, assembly included. Replaying the measured states gives the
// run's ticks without a plant, so the current solver and the baseline (bench/baseline/) see the
// same inputs. Host code (iostreams, vectors); the controller itself stays allocation-free.
#pragma once
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cmpc/axis_controller.hpp"

namespace cmpc::bench {

struct ReplayTick {
  std::int64_t k = 0;
  AxisMeasurement<double> m{};
};

struct ReplayRun {
  std::string name;  // scenario_controller_axis, from the file name (e.g. random_c1_x)
  bool c1 = true;
  Axis axis = Axis::X;
  bool random = false;
  std::vector<ReplayTick> ticks;
};

// False (with a message) if the file is unreadable or lacks a column.
inline bool read_run(const std::string& path, ReplayRun& run, std::string& err) {
  std::ifstream f(path);
  if (!f) {
    err = "cannot open " + path;
    return false;
  }
  const std::size_t slash = path.find_last_of('/');
  std::string base = path.substr(slash == std::string::npos ? 0 : slash + 1);
  if (base.size() > 4 && base.compare(base.size() - 4, 4, ".csv") == 0) base.resize(base.size() - 4);
  run.name = base;
  run.random = base.rfind("random", 0) == 0;
  std::string line;
  std::getline(f, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) head.push_back(c);
  }
  auto col = [&](const char* name) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name) return static_cast<int>(i);
    return -1;
  };
  const int c_axis = col("axis"), c_ctrl = col("controller"), c_com = col("com"),
            c_vel = col("com_vel"), c_acc = col("surface_acc");
  if (c_axis < 0 || c_ctrl < 0 || c_com < 0 || c_vel < 0 || c_acc < 0) {
    err = path + ": missing one of the columns axis, controller, com, com_vel, surface_acc";
    return false;
  }
  std::int64_t k = 0;
  while (std::getline(f, line)) {
    std::vector<std::string> v;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
    if (v.size() < head.size()) continue;
    run.c1 = v[static_cast<std::size_t>(c_ctrl)] == "c1";
    run.axis = v[static_cast<std::size_t>(c_axis)] == "y" ? Axis::Y : Axis::X;
    ReplayTick t;
    t.k = k++;
    t.m.com = std::stod(v[static_cast<std::size_t>(c_com)]);
    t.m.com_vel = std::stod(v[static_cast<std::size_t>(c_vel)]);
    t.m.surface_acc = std::stod(v[static_cast<std::size_t>(c_acc)]);
    run.ticks.push_back(t);
  }
  if (run.ticks.empty()) {
    err = path + ": no ticks";
    return false;
  }
  return true;
}

// The controller parameters of config/paper.toml for the run's scenario and axis (contract
// section 9: sine bounds +-0.04 / +-0.22 m/s^2, random bounds +-0.5 / +-0.75; jerk +-1 / +-2).
template <typename T>
AxisControllerParams<T> paper_params(const ReplayRun& run) {
  const bool y = run.axis == Axis::Y;
  const double a = run.random ? (y ? 0.75 : 0.5) : (y ? 0.22 : 0.04);
  const double j = y ? 2.0 : 1.0;
  AxisControllerParams<T> p;
  p.horizon_time = T(1);
  p.tail = TailMode::Hold;
  p.w_prev = T(0);
  p.bounds.a_min = T(-a);
  p.bounds.a_max = T(a);
  p.bounds.j_min = T(-j);
  p.bounds.j_max = T(j);
  return p;
}

template <typename T>
AxisMeasurement<T> measurement(const ReplayTick& t) {
  return {static_cast<T>(t.m.com), static_cast<T>(t.m.com_vel), static_cast<T>(t.m.surface_acc)};
}

}  // namespace cmpc::bench
