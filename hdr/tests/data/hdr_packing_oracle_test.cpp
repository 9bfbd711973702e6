// Bit-exactness of the small-float and shared-exponent codecs against the peer libraries, on the
// 100,000 packing oracle inputs in ../shared/oracles/packing (README.md there gives the layout):
// R11G11B10F and RGB9E5 from DirectXMath, half from Imath, 7e3 from DirectXTex.
//
// Where a peer departs from exact round-to-nearest-even (every such channel value is listed in
// peer_vs_ideal_mismatches.csv) our codecs deliberately give the exact result; those values
// are checked against the csv's ideal value instead, and must differ from the peer.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "probekit/hdr/7e3.h"
#include "probekit/hdr/r11g11b10f.h"
#include "probekit/hdr/rgb9e5.h"
#include "probekit/runtime/core/cpu_features.h"
#include "probekit/runtime/core/half.h"
#include "probekit/testing/shared_data.h"

namespace probekit {
namespace {

constexpr const char* kDir = "oracles/packing/";

template <class T>
std::vector<T> load_array(const std::string& name) {
  const auto bytes = testing::read_file_bytes(testing::shared_path(std::string(kDir) + name));
  std::vector<T> out(bytes.size() / sizeof(T));
  std::memcpy(out.data(), bytes.data(), out.size() * sizeof(T));
  return out;
}

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

// (local index, channel, format) -> ideal decoded value, from peer_vs_ideal_mismatches.csv.
using DeviationKey = std::tuple<std::size_t, int, std::string>;
std::map<DeviationKey, float> load_deviations() {
  const auto bytes = testing::read_file_bytes(testing::shared_path(std::string(kDir) + "peer_vs_ideal_mismatches.csv"));
  std::istringstream in(std::string(bytes.begin(), bytes.end()));
  std::string line;
  std::getline(in, line);  // header
  std::map<DeviationKey, float> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (f.size() < 8) continue;
    out[{std::stoul(f[0]), std::stoi(f[1]), f[2]}] = std::strtof(f[7].c_str(), nullptr);
  }
  return out;
}

class PackingOracle : public ::testing::Test {
 protected:
  void SetUp() override {
    PROBEKIT_REQUIRE_SHARED(std::string(kDir) + "inputs_rgb_f32.bin");
    inputs_ = load_array<float>("inputs_rgb_f32.bin");
    ASSERT_EQ(inputs_.size(), 300000u);
  }
  std::size_t count() const { return inputs_.size() / 3; }
  Vec3 input(std::size_t i) const { return {inputs_[3 * i], inputs_[3 * i + 1], inputs_[3 * i + 2]}; }

  std::vector<float> inputs_;
};

// Runs body(kernels) with the SIMD kernels (where this CPU has them) and again with the portable
// ones; body passes kernels on to the functions it tests.
template <class Body>
void for_both_paths(Body body) {
  for (const KernelChoice kernels : {KernelChoice::automatic, KernelChoice::portable}) {
    SCOPED_TRACE(kernels == KernelChoice::portable ? "portable kernels" : "automatic kernels");
    body(kernels);
  }
}

TEST_F(PackingOracle, R11G11B10FEncodeMatchesDirectXMathExceptItsDocumentedDeviations) {
  const auto peer = load_array<std::uint32_t>("r11g11b10f_dxm_u32.bin");
  const auto deviations = load_deviations();
  ASSERT_EQ(peer.size(), count());
  std::size_t checked_deviations = 0, mismatches = 0;
  for (std::size_t i = 0; i < count(); ++i) {
    const std::uint32_t ours = encode_r11g11b10f(input(i));
    const int shifts[3] = {0, 11, 22};
    const std::uint32_t masks[3] = {0x7ff, 0x7ff, 0x3ff};
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t our_code = (ours >> shifts[c]) & masks[c];
      const std::uint32_t peer_code = (peer[i] >> shifts[c]) & masks[c];
      const auto it = deviations.find({i, c, "r11g11b10f"});
      if (it != deviations.end()) {
        ++checked_deviations;
        const float decoded = c < 2 ? decode_float11(our_code) : decode_float10(our_code);
        EXPECT_EQ(bits(decoded), bits(it->second)) << "index " << i << " channel " << c << " input " << input(i)[c];
        EXPECT_NE(our_code, peer_code) << "listed deviation not reproduced by the oracle, index " << i;
      } else if (our_code != peer_code && ++mismatches <= 10) {
        ADD_FAILURE() << "index " << i << " channel " << c << " input bits 0x" << std::hex << bits(input(i)[c])
                      << " ours 0x" << our_code << " DirectXMath 0x" << peer_code;
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
  std::size_t listed = 0;
  for (const auto& [key, value] : deviations) listed += std::get<2>(key) == "r11g11b10f" ? 1 : 0;
  EXPECT_EQ(checked_deviations, listed);
  EXPECT_GT(listed, 3000u);  // all three deviation categories are present in this split
}

TEST_F(PackingOracle, R11G11B10FDecodeMatchesDirectXMathBitForBit) {
  const auto peer = load_array<std::uint32_t>("r11g11b10f_dxm_u32.bin");
  const auto decoded = load_array<std::uint32_t>("r11g11b10f_dxm_decoded_rgb_f32.bin");
  for (std::size_t i = 0; i < count(); ++i) {
    const Vec3 ours = decode_r11g11b10f(peer[i]);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(bits(ours[c]), decoded[3 * i + static_cast<std::size_t>(c)]) << i;
  }
}

TEST_F(PackingOracle, R11G11B10FBatchedEqualsScalarOnEveryInput) {
  for_both_paths([&](KernelChoice kernels) {
    std::vector<std::uint32_t> packed(count());
    encode_r11g11b10f(inputs_, packed, kernels);
    std::vector<float> back(inputs_.size());
    decode_r11g11b10f(packed, back, kernels);
    for (std::size_t i = 0; i < count(); ++i) {
      ASSERT_EQ(packed[i], encode_r11g11b10f(input(i))) << i;
      const Vec3 ref = decode_r11g11b10f(packed[i]);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(bits(back[3 * i + static_cast<std::size_t>(c)]), bits(ref[c])) << i;
    }
  });
}

TEST_F(PackingOracle, Rgb9e5MatchesDirectXMathBitForBit) {
  const auto peer = load_array<std::uint32_t>("rgb9e5_dxm_u32.bin");
  const auto decoded = load_array<std::uint32_t>("rgb9e5_dxm_decoded_rgb_f32.bin");
  for_both_paths([&](KernelChoice kernels) {
    std::vector<std::uint32_t> batch(count());
    encode_rgb9e5(inputs_, batch, kernels);
    std::vector<float> back(inputs_.size());
    decode_rgb9e5(peer, back, kernels);
    for (std::size_t i = 0; i < count(); ++i) {
      ASSERT_EQ(encode_rgb9e5(input(i)), peer[i])
          << "index " << i << " input " << input(i).x << "," << input(i).y << "," << input(i).z;
      ASSERT_EQ(batch[i], peer[i]) << i;
      const Vec3 ours = decode_rgb9e5(peer[i]);
      for (int c = 0; c < 3; ++c) {
        const std::size_t k = 3 * i + static_cast<std::size_t>(c);
        ASSERT_EQ(bits(ours[c]), decoded[k]) << i;
        ASSERT_EQ(bits(back[k]), decoded[k]) << i;
      }
    }
  });
}

TEST_F(PackingOracle, HalfMatchesImathBitForBitAndDirectXMathExceptNanPayloads) {
  const auto imath = load_array<std::uint16_t>("half_imath_rgb_u16.bin");
  const auto dxm = load_array<std::uint16_t>("half_dxm_rgb_u16.bin");
  const auto decoded = load_array<std::uint32_t>("half_decoded_rgb_f32.bin");
  ASSERT_EQ(imath.size(), inputs_.size());
  std::size_t nan_differences = 0;
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    const std::uint16_t ours = float_to_half(inputs_[k]);
    ASSERT_EQ(ours, imath[k]) << "value " << k << " bits 0x" << std::hex << bits(inputs_[k]);
    ASSERT_EQ(bits(half_to_float(imath[k])), decoded[k]) << k;
    if (ours != dxm[k]) {
      ASSERT_TRUE(std::isnan(inputs_[k])) << "only NaN payloads may differ from DirectXMath, value " << k;
      ASSERT_EQ(dxm[k] & 0x7e00, 0x7e00) << "DirectXMath sets the quiet bit";
      ++nan_differences;
    }
  }
  EXPECT_GT(nan_differences, 0u);
  for_both_paths([&](KernelChoice kernels) {
    std::vector<std::uint16_t> batch(inputs_.size());
    float_to_half_batch(inputs_, batch, kernels);
    std::vector<float> back(inputs_.size());
    half_to_float_batch(imath, back, kernels);
    for (std::size_t k = 0; k < inputs_.size(); ++k) {
      ASSERT_EQ(batch[k], imath[k]) << k;
      ASSERT_EQ(bits(back[k]), decoded[k]) << k;
    }
  });
}

TEST_F(PackingOracle, F7e3MatchesDirectXTexExceptItsStickyBitRounding) {
  const auto peer = load_array<std::uint16_t>("f7e3_dxtex_rgb_u16.bin");
  const auto decoded = load_array<std::uint32_t>("f7e3_dxtex_decoded_rgb_f32.bin");
  const auto deviations = load_deviations();
  std::size_t checked = 0;
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    const std::size_t i = k / 3;
    const int c = static_cast<int>(k % 3);
    const std::uint32_t ours = encode_7e3_channel(inputs_[k]);
    const auto it = deviations.find({i, c, "f7e3"});
    if (it != deviations.end()) {
      ++checked;
      EXPECT_EQ(bits(decode_7e3_channel(ours)), bits(it->second)) << "index " << i;
      EXPECT_NE(ours, peer[k]);
    } else {
      ASSERT_EQ(ours, peer[k]) << "index " << i << " channel " << c << " bits 0x" << std::hex << bits(inputs_[k]);
    }
    ASSERT_EQ(bits(decode_7e3_channel(peer[k])), decoded[k]) << k;
  }
  EXPECT_GT(checked, 0u);
  for_both_paths([&](KernelChoice kernels) {
    std::vector<std::uint32_t> packed(count());
    encode_7e3(inputs_, packed, kernels);
    for (std::size_t i = 0; i < count(); ++i) ASSERT_EQ(packed[i], encode_7e3(input(i))) << i;
  });
}

}  // namespace
}  // namespace probekit
