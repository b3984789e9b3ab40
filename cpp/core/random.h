#pragma once
/// Seeded randomness that every standard library and machine reproduces bit for bit: engines whose
/// output the C++ standard fixes (std::mt19937_64) or that are written out here (splitmix64), and
/// distributions derived here from their raw 64-bit output. The standard's distributions
/// (std::uniform_real_distribution, ...) are left alone: their algorithms differ between libraries.
#include <cstddef>
#include <cstdint>
#include <random>

namespace shapeblend {

/// One step of splitmix64 (Steele, Lea & Flood 2014): advances `state` and returns the next output.
inline std::uint64_t splitmix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/// A uniform real in [0, 1) from the top 53 bits of a 64-bit draw: (bits >> 11) · 2⁻⁵³.
inline double unit_real(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

/// The next uniform real in [0, 1) of a standard 64-bit Mersenne Twister.
inline double uniform_real(std::mt19937_64& engine) { return unit_real(engine()); }

/// A uniform integer in [0, n), n ≥ 1, by the modulo of one draw (its bias, below n / 2⁶⁴, is of no
/// concern for sampling choices).
inline int uniform_index(std::mt19937_64& engine, std::size_t n) { return static_cast<int>(engine() % n); }

}  // namespace shapeblend
