/// @file run_text.h
/// @brief Small text and time helpers shared by the parts of `ibatm run`.
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

namespace ibatm {

using RunClock = std::chrono::steady_clock;

inline double msSince(RunClock::time_point t)
{
    return std::chrono::duration<double, std::milli>(RunClock::now() - t).count();
}

inline std::string emitYaml(const YAML::Node& n)
{
    YAML::Emitter e;
    e << n;
    return e.c_str();
}

inline std::string formatNumber(const char* fmt, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

/// "42s", "3m07s", "2h05m".
inline std::string formatDuration(double seconds)
{
    const int s = int(std::lround(seconds));
    if (s < 60) return std::to_string(s) + "s";
    if (s < 3600) return std::to_string(s / 60) + "m" + formatNumber("%02.0f", double(s % 60)) + "s";
    return std::to_string(s / 3600) + "h" + formatNumber("%02.0f", double(s / 60 % 60)) + "m";
}

}  // namespace ibatm
