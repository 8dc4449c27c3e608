// Tech-notes §3 test vectors (verify/oa.py): mixture and product argmax within +-1 grid cell
// (0.0125 m/s, 0.005 rad), sub-model values of sector 5, no allocation per call.
#include "navigation/avoidance/bayesian_avoidance.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace bisnav {
namespace {

constexpr double kTolV = 0.0125 + 1e-9, kTolPhi = 0.005 + 1e-9;

std::array<double, 8> free8() { return {10, 10, 10, 10, 10, 10, 10, 10}; }

struct Vector {
  const char* name;
  std::array<double, 8> d;
  double mix_v, mix_phi, prod_v, prod_phi;
};

// Sectors are 1-based in the note (1 = rightmost); index i-1 here.
const Vector kVectors[] = {
    {"all free", {10, 10, 10, 10, 10, 10, 10, 10}, 1.500, 0.000, 1.500, 0.000},
    {"1.0 m sector 5", {10, 10, 10, 10, 1.0, 10, 10, 10}, 0.000, -0.400, 0.012, -0.390},
    {"3.0 m sector 5", {10, 10, 10, 10, 3.0, 10, 10, 10}, 1.375, -0.180, 1.450, -0.135},
    {"0.6 m sector 4", {10, 10, 10, 0.6, 10, 10, 10, 10}, 0.000, 0.400, 0.012, 0.390},
    {"0.8 m sector 8", {10, 10, 10, 10, 10, 10, 10, 0.8}, 0.650, -0.350, 1.050, -0.305},
    {"corridor 2+7", {10, 1.2, 10, 10, 10, 10, 1.2, 10}, 0.238, -0.380, 0.300, 0.000},
};

TEST(BayesianAvoidance, SectorCentresMatchTheNote) {
  BayesianAvoidance oa;
  const double expect_deg[8] = {-78.75, -56.25, -33.75, -11.25, 11.25, 33.75, 56.25, 78.75};
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(oa.sectorCentre(i) * 180.0 / M_PI, expect_deg[i], 1e-9);
}

TEST(BayesianAvoidance, SubModelOfSector5) {
  BayesianAvoidance oa;
  const auto near = oa.subModel(4).evaluate(1.5, 0.0, 1.0);
  EXPECT_NEAR(near.mu_v, 0.0043, 5e-5);
  EXPECT_NEAR(near.sigma_v, 0.0522, 5e-5);
  EXPECT_NEAR(near.mu_phi, -0.3994, 5e-5);
  EXPECT_NEAR(near.sigma_phi, 0.0502, 5e-5);
  const auto far = oa.subModel(4).evaluate(1.5, 0.0, 10.0);
  EXPECT_NEAR(far.mu_v, 1.5, 5e-5);
  EXPECT_NEAR(far.sigma_v, 1.5, 5e-5);
  EXPECT_NEAR(far.mu_phi, 0.0, 5e-5);
  EXPECT_NEAR(far.sigma_phi, 0.8, 5e-4);
}

TEST(BayesianAvoidance, MixtureTableOfTechNotes3) {
  BayesianAvoidance oa;
  for (const auto& t : kVectors) {
    const auto r = oa.fuse(1.5, 0.0, t.d);
    EXPECT_NEAR(r.v, t.mix_v, kTolV) << t.name;
    EXPECT_NEAR(r.phi, t.mix_phi, kTolPhi) << t.name;
  }
}

TEST(BayesianAvoidance, ProductTableOfTechNotes3) {
  AvoidanceOptions o;
  o.fusion = FusionKind::kProduct;
  BayesianAvoidance oa(o);
  for (const auto& t : kVectors) {
    const auto r = oa.fuse(1.5, 0.0, t.d);
    EXPECT_NEAR(r.v, t.prod_v, kTolV) << t.name;
    EXPECT_NEAR(r.phi, t.prod_phi, kTolPhi) << t.name;
  }
}

TEST(BayesianAvoidance, ReverseIsNotConstrainedByTheFrontLaser) {
  BayesianAvoidance oa;
  auto d = free8();
  d[4] = 0.3;
  const auto r = oa.fuse(-0.4, 0.1, d);
  EXPECT_NEAR(r.v, -0.4, kTolV);
  EXPECT_NEAR(r.phi, 0.1, kTolPhi);
}

TEST(BayesianAvoidance, WrongSectorCountOrNaNGivesTheSafeAnswer) {
  BayesianAvoidance oa;
  const std::array<double, 3> bad{10, 10, 10};
  EXPECT_EQ(oa.fuse(1.5, 0.0, bad).v, 0.0);
  auto d = free8();
  d[3] = std::nan("");
  EXPECT_NEAR(oa.fuse(1.5, 0.0, d).v, 0.0, kTolV);  // NaN counts as contact -> stop
}

TEST(BayesianAvoidance, DisplayGridIsNormalisedAndPeaksNearTheArgmax) {
  BayesianAvoidance oa;
  auto grid = oa.makeDisplayGrid();
  auto d = free8();
  d[4] = 1.0;
  const auto r = oa.fuse(1.5, 0.0, d);
  oa.fusedGrid(grid);
  ASSERT_EQ(grid.values.size(), 26u * 17u);
  float best = -1.0f;
  int ba = 0, bb = 0;
  for (int a = 0; a < grid.v_cells; ++a)
    for (int b = 0; b < grid.phi_cells; ++b)
      if (grid.values[static_cast<std::size_t>(a * grid.phi_cells + b)] > best) {
        best = grid.values[static_cast<std::size_t>(a * grid.phi_cells + b)];
        ba = a;
        bb = b;
      }
  EXPECT_FLOAT_EQ(best, 1.0f);
  const double dv = (grid.v_max - grid.v_min) / (grid.v_cells - 1), dp = (grid.phi_max - grid.phi_min) / (grid.phi_cells - 1);
  EXPECT_NEAR(grid.v_min + ba * dv, r.v, dv);
  EXPECT_NEAR(grid.phi_min + bb * dp, r.phi, dp);
}

TEST(BayesianAvoidance, NSectorsGeneralise) {
  AvoidanceOptions o;
  o.sectors = 16;
  BayesianAvoidance oa(o);
  std::array<double, 16> d;
  d.fill(10.0);
  EXPECT_NEAR(oa.fuse(1.5, 0.0, d).v, 1.5, kTolV);
  d[8] = 0.8;  // just left of the axis
  const auto r = oa.fuse(1.5, 0.0, d);
  EXPECT_LT(r.v, 0.05);
  EXPECT_LT(r.phi, -0.3);
  AvoidanceOptions bad;
  bad.sectors = 0;
  EXPECT_THROW(BayesianAvoidance{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace bisnav

namespace bisnav {
namespace {

TEST(BayesianAvoidance, RefinementStaysWithinHalfACellAndRecoversTheFreeCommand) {
  AvoidanceOptions o;
  o.refine = true;
  BayesianAvoidance fine(o);
  BayesianAvoidance coarse;
  std::array<double, 8> d{10, 10, 10, 10, 10, 10, 10, 10};
  const auto r = fine.fuse(1.234, 0.0123, d);
  EXPECT_NEAR(r.v, 1.234, 2e-3);
  EXPECT_NEAR(r.phi, 0.0123, 5e-4);
  d[4] = 3.0;
  const auto a = fine.fuse(1.5, 0.0, d), b = coarse.fuse(1.5, 0.0, d);
  EXPECT_LE(std::fabs(a.v - b.v), 0.0125 / 2 + 1e-12);
  EXPECT_LE(std::fabs(a.phi - b.phi), 0.005 / 2 + 1e-12);
}

TEST(BayesianAvoidance, PolishGivesTheExactFreeCommandAndKeepsTheTable) {
  AvoidanceOptions o;
  o.polish = true;
  BayesianAvoidance polished(o);
  std::array<double, 8> d = free8();
  const auto r = polished.fuse(1.2345, 0.0123, d);
  EXPECT_NEAR(r.v, 1.2345, 1e-9);  // the grid alone gives the nearest node (0.0125 m/s, 0.005 rad steps)
  EXPECT_NEAR(r.phi, 0.0123, 1e-9);
  for (const auto& v : kVectors) {
    const auto m = polished.fuse(1.5, 0.0, v.d);
    EXPECT_NEAR(m.v, v.mix_v, 2 * kTolV) << v.name;  // within one cell of the grid argmax, itself +-1 cell
    EXPECT_NEAR(m.phi, v.mix_phi, 2 * kTolPhi) << v.name;
  }
}

}  // namespace
}  // namespace bisnav
