// Thermal zeroing: table validation, interpolation, clamping with range flags, LM335 conversion, DAC
// nulling within half a DAC step, and the digital remainder.
#include <cmath>
#include <cstdint>
#include <limits>

#include <gtest/gtest.h>

#include "fake_hal.hpp"
#include "fw_error.h"
#include "fw_thermal_table.h"

namespace {

fw_thermal_params_t params() {
  fw_thermal_params_t p;
  fw_thermal_default_params(&p);
  return p;
}

// Three rows: 10, 20, 40 degC; offsets chosen so that each gyro has its own slope.
fw_thermal_table_t three_rows() {
  fw_thermal_table_t t{};
  t.count = 3;
  t.points[0] = {10.0f, {0.010f, -0.020f, 0.000f}};
  t.points[1] = {20.0f, {0.020f, -0.010f, 0.005f}};
  t.points[2] = {40.0f, {0.060f, 0.030f, -0.005f}};
  return t;
}

class FwThermal : public ::testing::Test {
 protected:
  void SetUp() override { fake_hal::reset(); }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }
};

TEST_F(FwThermal, InterpolatesLinearlyInsideEachSegment) {
  const auto table = three_rows();
  fw_thermal_lookup_t r;
  ASSERT_EQ(fw_thermal_table_lookup(&table, 15.0f, &r), FW_OK);
  EXPECT_NEAR(r.gyro_offset_v[0], 0.015f, 1e-7);
  EXPECT_NEAR(r.gyro_offset_v[1], -0.015f, 1e-7);
  EXPECT_NEAR(r.gyro_offset_v[2], 0.0025f, 1e-7);
  EXPECT_FALSE(r.below_range);
  EXPECT_FALSE(r.above_range);

  ASSERT_EQ(fw_thermal_table_lookup(&table, 35.0f, &r), FW_OK);  // 3/4 of the way from 20 to 40
  EXPECT_NEAR(r.gyro_offset_v[0], 0.050f, 1e-7);
  EXPECT_NEAR(r.gyro_offset_v[1], 0.020f, 1e-7);
  EXPECT_NEAR(r.gyro_offset_v[2], -0.0025f, 1e-7);
}

TEST_F(FwThermal, RowsAndEndsAreExact) {
  const auto table = three_rows();
  for (unsigned i = 0; i < table.count; ++i) {
    fw_thermal_lookup_t r;
    ASSERT_EQ(fw_thermal_table_lookup(&table, table.points[i].temperature_c, &r), FW_OK);
    for (unsigned g = 0; g < FW_THERMAL_GYROS; ++g) {
      EXPECT_FLOAT_EQ(r.gyro_offset_v[g], table.points[i].gyro_offset_v[g]) << i << " " << g;
    }
    EXPECT_FALSE(r.below_range || r.above_range) << "a row's own temperature is in range";
  }
}

TEST_F(FwThermal, ClampsAndFlagsOutsideTheTable) {
  const auto table = three_rows();
  fw_thermal_lookup_t r;
  ASSERT_EQ(fw_thermal_table_lookup(&table, -5.0f, &r), FW_OK);
  EXPECT_TRUE(r.below_range);
  EXPECT_FALSE(r.above_range);
  EXPECT_FLOAT_EQ(r.gyro_offset_v[0], 0.010f);
  EXPECT_FLOAT_EQ(r.gyro_offset_v[1], -0.020f);

  ASSERT_EQ(fw_thermal_table_lookup(&table, 80.0f, &r), FW_OK);
  EXPECT_FALSE(r.below_range);
  EXPECT_TRUE(r.above_range);
  EXPECT_FLOAT_EQ(r.gyro_offset_v[0], 0.060f);
  EXPECT_FLOAT_EQ(r.gyro_offset_v[2], -0.005f);
}

TEST_F(FwThermal, InterpolationIsContinuousAndMonotoneAcrossTheTable) {
  const auto table = three_rows();
  float previous = -1.0f;
  for (float t = 0.0f; t <= 50.0f; t += 0.25f) {
    fw_thermal_lookup_t r;
    ASSERT_EQ(fw_thermal_table_lookup(&table, t, &r), FW_OK);
    EXPECT_GE(r.gyro_offset_v[0], previous - 1e-7f) << t;  // gyro x rises in every segment
    if (previous >= 0.0f) {
      EXPECT_LE(r.gyro_offset_v[0] - previous, 0.0021f) << "a jump at " << t;  // slope <= 2 mV/degC
    }
    previous = r.gyro_offset_v[0];
  }
}

TEST_F(FwThermal, OneRowTableIsConstant) {
  fw_thermal_table_t table{};
  table.count = 1;
  table.points[0] = {25.0f, {0.001f, 0.002f, 0.003f}};
  fw_thermal_lookup_t r;
  ASSERT_EQ(fw_thermal_table_lookup(&table, 25.0f, &r), FW_OK);
  EXPECT_FALSE(r.below_range || r.above_range);
  ASSERT_EQ(fw_thermal_table_lookup(&table, 30.0f, &r), FW_OK);
  EXPECT_TRUE(r.above_range);
  EXPECT_FLOAT_EQ(r.gyro_offset_v[2], 0.003f);
}

TEST_F(FwThermal, MalformedTablesAreRefused) {
  fw_thermal_lookup_t r;
  auto table = three_rows();
  table.count = 0;
  EXPECT_EQ(fw_thermal_table_lookup(&table, 20.0f, &r), FW_ERR_TABLE);
  table.count = FW_THERMAL_TABLE_MAX_POINTS + 1;
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_ERR_TABLE);

  table = three_rows();
  table.points[2].temperature_c = 20.0f;  // not strictly increasing
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_ERR_TABLE);
  table = three_rows();
  table.points[1].temperature_c = 5.0f;  // decreasing
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_ERR_TABLE);
  table = three_rows();
  table.points[1].gyro_offset_v[2] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_ERR_TABLE);
  table = three_rows();
  table.points[0].temperature_c = -std::numeric_limits<float>::infinity();
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_ERR_TABLE);

  table = three_rows();
  table.points[2].temperature_c = FW_THERMAL_TABLE_MAX_C + 1.0f;  // not a temperature the LM335 measured
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_ERR_TABLE);
  table = three_rows();
  table.points[0].gyro_offset_v[1] = -FW_THERMAL_OFFSET_LIMIT_V - 0.01f;  // beyond the supply
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_ERR_TABLE);

  table = three_rows();
  EXPECT_EQ(fw_thermal_table_validate(&table), FW_OK);
  EXPECT_EQ(fw_thermal_table_lookup(&table, std::numeric_limits<float>::quiet_NaN(), &r), FW_ERR_ARG);
  EXPECT_EQ(fw_thermal_table_lookup(nullptr, 20.0f, &r), FW_ERR_ARG);
  EXPECT_EQ(fw_thermal_table_lookup(&table, 20.0f, nullptr), FW_ERR_ARG);
}

TEST_F(FwThermal, NominalTableIsValidAndZero) {
  fw_thermal_table_t table;
  fw_thermal_nominal_table(&table);
  ASSERT_EQ(fw_thermal_table_validate(&table), FW_OK);
  fw_thermal_lookup_t r;
  ASSERT_EQ(fw_thermal_table_lookup(&table, 25.0f, &r), FW_OK);
  for (float offset : r.gyro_offset_v) {
    EXPECT_EQ(offset, 0.0f);
  }
}

TEST_F(FwThermal, Lm335CodeToTemperatureInvertsTheNominalChain) {
  const auto p = params();
  // 25 degC: LM335 at 2.98 V = the reference, amplifier output 2.5 V: code 2047 has its centre at
  // 2047.5 LSB = 2.49939 V, i.e. 25 - 0.5 * 5/4096/10/0.01 = 24.9939 degC.
  EXPECT_NEAR(fw_thermal_temperature_c(2047, &p), 25.0 - 0.5 * 5.0 / 4096 / 10 / 0.01, 1e-4);
  // One code = 5/4096 V / 10 / 10 mV = 0.01221 degC.
  EXPECT_NEAR(fw_thermal_temperature_c(2047 + 819, &p) - fw_thermal_temperature_c(2047, &p),
              819 * 5.0 / 4096 / 10 / 0.01, 1e-3);
}

}  // namespace

namespace {

class FwDacNull : public ::testing::Test {
 protected:
  void SetUp() override { fake_hal::reset(); }
  void TearDown() override { EXPECT_TRUE(fake_hal::device().assert_failures.empty()); }
  fw_thermal_params_t p = params();
};

TEST_F(FwDacNull, ZeroOffsetIsMidCode) {
  fw_dac_null_t r;
  ASSERT_EQ(fw_dac_null_offset_v(0.0f, &p, &r), FW_OK);
  EXPECT_EQ(r.dac_code, 128);
  EXPECT_FALSE(r.saturated);
  EXPECT_EQ(r.remainder_v, 0.0f);
  EXPECT_EQ(r.remainder_codes, 0.0f);
}

TEST_F(FwDacNull, SweepNullsWithinHalfAStepAndRemainderMatches) {
  const double step = 0.3 / 256;
  const double lsb = 5.0 / 4096;
  // The DAC spans -128 .. +127 steps around mid: sweep a bit less than that, finely.
  for (int i = -14900; i <= 14800; ++i) {
    const float offset = static_cast<float>(i * 1e-5);  // -0.149 .. +0.148 V
    fw_dac_null_t r;
    ASSERT_EQ(fw_dac_null_offset_v(offset, &p, &r), FW_OK);
    ASSERT_FALSE(r.saturated) << offset;
    const double trim = (static_cast<int>(r.dac_code) - 128) * step;
    const double remainder = offset - trim;
    ASSERT_LE(std::fabs(remainder), step / 2 + 1e-7) << offset;
    ASSERT_NEAR(r.remainder_v, remainder, 1e-7) << offset;
    ASSERT_NEAR(r.remainder_codes, remainder * 10 / lsb, 1e-3) << offset;
    ASSERT_LE(std::fabs(r.remainder_codes), 0.5 * step * 10 / lsb + 1e-3);  // <= 4.8 codes
  }
}

TEST_F(FwDacNull, BeyondTheSpanSaturatesAtTheEndCodes) {
  fw_dac_null_t r;
  ASSERT_EQ(fw_dac_null_offset_v(0.5f, &p, &r), FW_OK);
  EXPECT_EQ(r.dac_code, 255);
  EXPECT_TRUE(r.saturated);
  EXPECT_NEAR(r.remainder_v, 0.5 - 127 * 0.3 / 256, 1e-6);
  ASSERT_EQ(fw_dac_null_offset_v(-1e9f, &p, &r), FW_OK);
  EXPECT_EQ(r.dac_code, 0);
  EXPECT_TRUE(r.saturated);
  // The last offsets the end codes still null within half a step are not saturated.
  ASSERT_EQ(fw_dac_null_offset_v(static_cast<float>(127.4 * 0.3 / 256), &p, &r), FW_OK);
  EXPECT_EQ(r.dac_code, 255);
  EXPECT_FALSE(r.saturated);
  ASSERT_EQ(fw_dac_null_offset_v(static_cast<float>(-128.4 * 0.3 / 256), &p, &r), FW_OK);
  EXPECT_EQ(r.dac_code, 0);
  EXPECT_FALSE(r.saturated);
  ASSERT_EQ(fw_dac_null_offset_v(static_cast<float>(-128.6 * 0.3 / 256), &p, &r), FW_OK);
  EXPECT_TRUE(r.saturated);
}

TEST_F(FwDacNull, OffsetInCodesIsTheSameAsInVolts) {
  // 41 codes at the ADC = 41 * 5/4096 / 10 V at the sensor = 5.005 mV = 4.27 steps -> code 132.
  fw_dac_null_t from_codes;
  fw_dac_null_t from_volts;
  ASSERT_EQ(fw_dac_null_offset_codes(41.0f, &p, &from_codes), FW_OK);
  ASSERT_EQ(fw_dac_null_offset_v(static_cast<float>(41 * 5.0 / 4096 / 10), &p, &from_volts), FW_OK);
  EXPECT_EQ(from_codes.dac_code, 132);
  EXPECT_EQ(from_codes.dac_code, from_volts.dac_code);
  EXPECT_NEAR(from_codes.remainder_codes, from_volts.remainder_codes, 1e-4);
  EXPECT_NEAR(from_codes.remainder_codes, 41 - 4 * 0.3 / 256 * 10 / (5.0 / 4096), 1e-3);
}

TEST_F(FwDacNull, BadArgumentsAreRefused) {
  fw_dac_null_t r;
  EXPECT_EQ(fw_dac_null_offset_v(std::numeric_limits<float>::quiet_NaN(), &p, &r), FW_ERR_ARG);
  EXPECT_EQ(fw_dac_null_offset_v(std::numeric_limits<float>::infinity(), &p, &r), FW_ERR_ARG);
  EXPECT_EQ(fw_dac_null_offset_v(0.0f, nullptr, &r), FW_ERR_ARG);
  EXPECT_EQ(fw_dac_null_offset_v(0.0f, &p, nullptr), FW_ERR_ARG);
  auto bad = p;
  bad.dac_trim_step_v = 0.0f;
  EXPECT_EQ(fw_dac_null_offset_v(0.0f, &bad, &r), FW_ERR_ARG);
}

TEST_F(FwDacNull, ZeroingCombinesLookupAndNulling) {
  const auto table = three_rows();
  // The code whose temperature is nearest 15 degC: 25 degC is 2047.5, one degC is 81.92 codes.
  const auto code = static_cast<std::uint16_t>(std::lround(2047.5 - 10 * 81.92 - 0.5));
  fw_thermal_zeroing_t z;
  ASSERT_EQ(fw_thermal_zeroing(&table, &p, code, &z), FW_OK);
  EXPECT_NEAR(z.temperature_c, 15.0, 0.01);
  EXPECT_FALSE(z.out_of_range);
  EXPECT_FALSE(z.saturated);
  for (unsigned g = 0; g < FW_THERMAL_GYROS; ++g) {
    fw_dac_null_t expected;
    ASSERT_EQ(fw_dac_null_offset_v(z.lookup.gyro_offset_v[g], &p, &expected), FW_OK);
    EXPECT_EQ(z.gyro[g].dac_code, expected.dac_code);
  }
  EXPECT_EQ(z.gyro[0].dac_code, 128 + std::lround(0.015 / (0.3 / 256)));

  ASSERT_EQ(fw_thermal_zeroing(&table, &p, 4095, &z), FW_OK);  // 49.99 degC: above the 40 degC row
  EXPECT_TRUE(z.out_of_range);
  ASSERT_EQ(fw_thermal_zeroing(&table, &p, 0, &z), FW_OK);  // 0 degC: below the 10 degC row
  EXPECT_TRUE(z.out_of_range);

  auto broken = table;
  broken.count = 0;
  EXPECT_EQ(fw_thermal_zeroing(&broken, &p, 2047, &z), FW_ERR_TABLE);
}

TEST_F(FwDacNull, CorrectCodeSubtractsTheRemainderRoundedAndClamped) {
  EXPECT_EQ(fw_thermal_correct_code(2000, 3.4f), 1997);
  EXPECT_EQ(fw_thermal_correct_code(2000, -3.6f), 2004);
  EXPECT_EQ(fw_thermal_correct_code(2, 4.0f), 0);
  EXPECT_EQ(fw_thermal_correct_code(4093, -4.0f), 4095);
  EXPECT_EQ(fw_thermal_correct_code(100, std::numeric_limits<float>::quiet_NaN()), 0);
}

}  // namespace

// The extremes validation lets through still zero at every thermal code: adjacent rows of opposite
// extreme offsets, spread over the whole temperature range, keep the interpolation finite.
TEST_F(FwThermal, ExtremeValidTableZeroesAtEveryCode) {
  fw_thermal_table_t table{};
  table.count = FW_THERMAL_TABLE_MAX_POINTS;
  for (unsigned i = 0; i < table.count; ++i) {
    table.points[i].temperature_c =
        FW_THERMAL_TABLE_MIN_C + (FW_THERMAL_TABLE_MAX_C - FW_THERMAL_TABLE_MIN_C) * static_cast<float>(i) / 15.0f;
    for (unsigned g = 0; g < FW_THERMAL_GYROS; ++g)
      table.points[i].gyro_offset_v[g] = ((i + g) % 2 == 0 ? 1.0f : -1.0f) * FW_THERMAL_OFFSET_LIMIT_V;
  }
  ASSERT_EQ(fw_thermal_table_validate(&table), FW_OK);
  const fw_thermal_params_t p = params();
  for (std::uint32_t code = 0; code < 4096; ++code) {
    fw_thermal_zeroing_t z;
    ASSERT_EQ(fw_thermal_zeroing(&table, &p, static_cast<std::uint16_t>(code), &z), FW_OK) << code;
    for (const auto& gyro : z.gyro) EXPECT_TRUE(std::isfinite(gyro.remainder_v)) << code;
  }
}
