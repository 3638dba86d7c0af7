#pragma once

// Reading doubles from a libFuzzer input, shared by the fuzz targets of diffbot_sim and
// diffbot_control. Header-only, ROS-free.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace diffbot_testing
{

/**
 * \brief Consumes a fuzzer input 8 bytes at a time; past its end every value reads as zero bits.
 */
class FuzzInput
{
public:
  /// \param data the fuzzer's bytes \param size their number
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  /// \brief The next 8 bytes as they are: any double, NaN, infinities and subnormals included.
  double raw()
  {
    const uint64_t bits = next();
    double value = 0.0;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }

  /// \brief The next 8 bytes mapped uniformly onto [lo, hi] (finite lo <= hi).
  double uniform(double lo, double hi)
  {
    const double unit = static_cast<double>(next() >> kMantissaShift) * kUnitScale;  // [0, 1]
    return lo + (hi - lo) * unit;
  }

  /// \brief The next 8 bytes mapped log-uniformly onto [lo, hi] (0 < lo <= hi).
  double logUniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }

  /// \brief A value in [lo, hi] with either sign: the sign from one bit, the magnitude log-uniform,
  ///        or exactly zero (lo > 0).
  double signedLog(double lo, double hi)
  {
    const uint64_t bits = next();
    if ((bits & kZeroMask) == 0)
    {
      return 0.0;
    }
    const double magnitude = std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) *
                                                         static_cast<double>(bits >> kMantissaShift) * kUnitScale);
    return (bits & kSignBit) ? -magnitude : magnitude;
  }

  /// \brief The next 8 bytes as an integer in [lo, hi].
  uint64_t integer(uint64_t lo, uint64_t hi) { return lo + next() % (hi - lo + 1); }

  /// \brief True while unread bytes remain.
  bool more() const { return offset_ < size_; }

private:
  static constexpr int kMantissaShift = 11;                  ///< keep 53 bits: exact in a double
  static constexpr double kUnitScale = 1.0 / 9007199254740991.0;  ///< 1 / (2^53 - 1)
  static constexpr uint64_t kZeroMask = 0x7;                 ///< 1 in 8 values is zero
  static constexpr uint64_t kSignBit = 0x8;

  uint64_t next()
  {
    uint64_t bits = 0;
    for (size_t i = 0; i < sizeof bits && offset_ < size_; ++i, ++offset_)
    {
      bits |= static_cast<uint64_t>(data_[offset_]) << (8 * i);
    }
    return bits;
  }

  const uint8_t* data_;
  size_t size_;
  size_t offset_ = 0;
};

}  // namespace diffbot_testing
