// Per-trial tolerances of the electronics (gain stage, Sallen-Key parts) and the ADC's static errors.
#include <gtest/gtest.h>

#include <cmath>

#include "hil/device/adc_errors.hpp"
#include "hil/device/analog_chain.hpp"
#include "hil/device/sar_adc.hpp"
#include "hil/run/scenario.hpp"

namespace {

const std::filesystem::path kProfiles = std::filesystem::path(HIL_SOURCE_DIR) / "virtual-device/profiles";

TEST(ChainErrors, NominalPartsGiveExactlyTheNominalFilter) {
  const auto ideal = hil::harness::load_profile(kProfiles / "ideal.yaml");
  const auto e = hil::device::draw_chain_errors(ideal.channels(3), ideal, 1);
  EXPECT_EQ(e.filter_cutoff_hz(), ideal.filter_cutoff_hz());  // bit for bit
  EXPECT_EQ(e.filter_q(), ideal.filter_q());
  EXPECT_EQ(e.amplifier_offset_v(), 0.0);
  EXPECT_EQ(e.amplifier_gain_error(), 0.0);
}

TEST(ChainErrors, TolerancesMoveCutoffAndQWithinTheirBounds) {
  const auto paper = hil::harness::load_profile(kProfiles / "paper.yaml");
  const double r = paper.filter_resistor_tolerance(), c = paper.filter_capacitor_tolerance();
  // fc ∝ 1/sqrt(R1 R2 C1 C2): the extreme parts bound it.
  const double fc_lo = paper.filter_cutoff_hz() / ((1 + r) * std::sqrt((1 + c) * (1 + c)));
  const double fc_hi = paper.filter_cutoff_hz() / ((1 - r) * std::sqrt((1 - c) * (1 - c)));
  double spread = 0;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    const auto e = hil::device::draw_chain_errors(paper.channels(5), paper, seed);
    EXPECT_GE(e.filter_cutoff_hz(), fc_lo);
    EXPECT_LE(e.filter_cutoff_hz(), fc_hi);
    EXPECT_NEAR(e.filter_q(), paper.filter_q(), 0.1);
    EXPECT_LE(std::abs(e.amplifier_offset_v()), paper.amplifier_offset_range_v());
    EXPECT_LE(std::abs(e.amplifier_gain_error()), paper.amplifier_gain_error_range());
    spread = std::max(spread, std::abs(e.filter_cutoff_hz() - paper.filter_cutoff_hz()));
  }
  EXPECT_GT(spread, 0.2);  // 5 % capacitors do move a 14 Hz cut-off by tenths of a hertz
  EXPECT_EQ(hil::device::draw_chain_errors(paper.channels(5), paper, 9).SerializeAsString(),
            hil::device::draw_chain_errors(paper.channels(5), paper, 9).SerializeAsString());
}

TEST(AdcErrors, IdealProfileKeepsTheIdealThresholds) {
  const auto ideal = hil::harness::load_profile(kProfiles / "ideal.yaml");
  EXPECT_TRUE(hil::device::draw_adc_errors(ideal, 1).threshold_v.empty());
}

TEST(AdcErrors, DnlAndInlAreWhatTheProfileAsks) {
  auto profile = hil::harness::load_profile(kProfiles / "ideal.yaml");
  profile.set_adc_dnl_rms_lsb(0.3);
  const auto model = hil::device::draw_adc_errors(profile, 5);
  ASSERT_EQ(model.threshold_v.size(), 4096u);
  const double lsb = profile.adc_reference_v() / 4096;
  double sum_sq = 0;
  for (int k = 2; k < 4096; ++k) {
    const double dnl = (model.threshold_v[k] - model.threshold_v[k - 1]) / lsb - 1;
    sum_sq += dnl * dnl;
  }
  EXPECT_NEAR(std::sqrt(sum_sq / 4094), 0.3, 0.03);
  EXPECT_LT(model.record.max_abs_inl_lsb(), 2.0);  // bounded, not a random walk
  profile.set_adc_dnl_rms_lsb(0);
  profile.set_adc_inl_bow_range_lsb(2);
  const auto bow = hil::device::draw_adc_errors(profile, 5);
  EXPECT_NEAR(bow.record.max_abs_inl_lsb(), std::abs(bow.record.inl_bow_lsb()), 0.01);
}

TEST(AdcErrors, TheSarConvertsAgainstTheDrawnThresholds) {
  auto profile = hil::harness::load_profile(kProfiles / "ideal.yaml");
  profile.set_adc_offset_range_lsb(3);
  profile.set_adc_gain_error_range(0.01);
  const auto model = hil::device::draw_adc_errors(profile, 2);
  hil::device::SarAdc::Params params;
  params.threshold_v = model.threshold_v;
  hil::device::SarAdc adc(params);
  for (double v : {0.3, 1.7, 2.5, 4.2}) {
    std::vector<hil::device::SarAdc::Scan> scans;
    const int64_t t0 = adc.edge_time_ns(adc.first_edge_at_or_after(static_cast<int64_t>(v * 1e9)));
    adc.run_until(t0, [v](unsigned, int64_t) { return v; }, scans);
    adc.trigger(t0);
    adc.run_until(t0 + 200'000, [v](unsigned, int64_t) { return v; }, scans);
    ASSERT_EQ(scans.size(), 1u);
    // Monotonic thresholds: the code is the number of thresholds at or below v, less one.
    const auto code = std::upper_bound(model.threshold_v.begin(), model.threshold_v.end(), v) - model.threshold_v.begin() - 1;
    EXPECT_EQ(scans[0].codes[0], code) << v;
  }
}

}  // namespace
