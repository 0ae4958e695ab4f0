// Tests of common/ctrnn.h against a 2-neuron network worked by hand.
//
//   tau_i dy_i/dt = -y_i + sum_j w_ji sigma(y_j - theta_j) + sum_k n_ki s_k,  o_i = sigma(y_i - theta_i)
//
// The hand network (GenomeShape{2 neurons, 2 sensors}, 2 + 4 + 2 + 4 = 12 genes):
//   tau   = (0.5, 0.25)                  so 1/tau = (2, 4)
//   w(0,0) = 1    w(0,1) = 2             (w(j,i): from neuron j to neuron i)
//   w(1,0) = -3   w(1,1) = 0.5
//   theta = (-ln 3, ln 3)                so at y = 0: sigma(0 - theta_0) = sigma(ln 3)  = 1/(1 + 1/3) = 3/4
//                                                     sigma(0 - theta_1) = sigma(-ln 3) = 1/(1 + 3)   = 1/4
//   n(0,0) = 1    n(0,1) = -1            (n(k,i): from sensor k to neuron i)
//   n(1,0) = 0.5  n(1,1) = 2
//   s     = (0.2, 0.4)
// Sensor drive:  d_0 = n(0,0) s_0 + n(1,0) s_1 = 0.2 + 0.2 = 0.4
//                d_1 = n(0,1) s_0 + n(1,1) s_1 = -0.2 + 0.8 = 0.6
// Synaptic input at y = 0:
//                syn_0 = w(0,0) 3/4 + w(1,0) 1/4 = 0.75 - 0.75 = 0
//                syn_1 = w(0,1) 3/4 + w(1,1) 1/4 = 1.5 + 0.125 = 1.625
// Derivative at y = 0:
//                k1 = (2 (0 + 0 + 0.4), 4 (0 + 1.625 + 0.6)) = (0.8, 8.9)
// Some wrong readings of the equation would give, at y = 0:
//   w read transposed (w(i,j) as from j to i): syn = (1*3/4 + 2*1/4, -3*3/4 + 0.5*1/4) = (1.25, -2.125),
//                                              k1 = (3.3, -6.1)
//   n read transposed: d = (1*0.2 - 1*0.4, 0.5*0.2 + 2*0.4) = (-0.2, 0.9), k1 = (-0.4, 10.1)
//   theta ignored:     syn = (0.5 - 1.5, 1 + 0.25) = (-1, 1.25), k1 = (-1.2, 7.4)
//   tau multiplied:    k1 = (0.5 * 0.4, 0.25 * 2.225) = (0.2, 0.55625)
// The multi-digit constants below were evaluated with 40-digit arithmetic (mpmath) from the
// formulas written next to them.
#include "common/ctrnn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "common/genome.h"
#include "common/morphology.h"
#include "common/rng.h"

namespace chainlab {
namespace {

constexpr double kTol = 1e-12;

::testing::AssertionResult HasSubstr(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

Genome HandGenome() {
  const GenomeShape shape{2, 2};
  Genome g(shape);
  g.tau(0) = 0.5;
  g.tau(1) = 0.25;
  g.w(0, 0) = 1.0;
  g.w(0, 1) = 2.0;
  g.w(1, 0) = -3.0;
  g.w(1, 1) = 0.5;
  g.theta(0) = -std::log(3.0);
  g.theta(1) = std::log(3.0);
  g.n(0, 0) = 1.0;
  g.n(0, 1) = -1.0;
  g.n(1, 0) = 0.5;
  g.n(1, 1) = 2.0;
  return g;
}

Eigen::VectorXd HandSensors() {
  Eigen::VectorXd s(2);
  s << 0.2, 0.4;
  return s;
}

TEST(Ctrnn, HandGenomeIsValidUnderWideBiasRanges) {
  // theta = +-ln 3 = +-1.0986 is outside the paper's [-1, 1] but inside the original code's [-4, 4].
  const Status status = ValidateGenome(HandGenome(), GenomeShape{2, 2}, WideBiasRanges());
  EXPECT_TRUE(status.ok()) << status.message();
}

TEST(Ctrnn, StartsAtZeroStateWithOutputsSigmaOfMinusTheta) {
  const Ctrnn net(HandGenome(), Integrator::kRungeKutta4);
  EXPECT_EQ(net.neurons(), 2);
  ASSERT_EQ(net.state().size(), 2);
  EXPECT_EQ(net.state()(0), 0.0);
  EXPECT_EQ(net.state()(1), 0.0);
  const Eigen::VectorXd o = net.Outputs();
  ASSERT_EQ(o.size(), 2);
  EXPECT_NEAR(o(0), 0.75, kTol);  // sigma(0 + ln 3) = 3/4
  EXPECT_NEAR(o(1), 0.25, kTol);  // sigma(0 - ln 3) = 1/4
}

TEST(Ctrnn, ForwardEulerStepFromZeroMatchesHandValues) {
  Ctrnn net(HandGenome(), Integrator::kForwardEuler);
  net.Step(HandSensors(), 0.01);
  // y = 0 + h k1 = 0.01 (0.8, 8.9) = (0.008, 0.089)
  EXPECT_NEAR(net.state()(0), 0.008, kTol);
  EXPECT_NEAR(net.state()(1), 0.089, kTol);
  // o_0 = sigma(0.008 + ln 3) = 3 / (3 + e^-0.008)   = 0.75149699801997911812
  // o_1 = sigma(0.089 - ln 3) = 1 / (1 + 3 e^-0.089) = 0.26705573334765525565
  const Eigen::VectorXd o = net.Outputs();
  EXPECT_NEAR(o(0), 0.75149699801997911812, kTol);
  EXPECT_NEAR(o(1), 0.26705573334765525565, kTol);
}

TEST(Ctrnn, ForwardEulerSecondStepUsesDecayAndTheNewSensors) {
  Ctrnn net(HandGenome(), Integrator::kForwardEuler);
  net.Step(HandSensors(), 0.01);  // y1 = (0.008, 0.089), as above
  Eigen::VectorXd s2(2);
  s2 << 1.0, 0.0;
  net.Step(s2, 0.01);
  // New drive: d = (n(0,0) 1 + n(1,0) 0, n(0,1) 1 + n(1,1) 0) = (1, -1).
  // sigma(y1 - theta) = (0.75149699801997911812, 0.26705573334765525565) (the outputs above)
  // syn_0 = 1 * 0.7514969980 - 3 * 0.2670557333   = -0.049670202022986648823
  // syn_1 = 2 * 0.7514969980 + 0.5 * 0.2670557333 =  1.6365218627137858641
  // k_0 = 2 (-0.008 - 0.0496702020 + 1) = 1.8846595959540267024
  // k_1 = 4 (-0.089 + 1.6365218627 - 1) = 2.1900874508551434562
  // y2 = y1 + 0.01 k = (0.026846595959540267024, 0.11090087450855143456)
  EXPECT_NEAR(net.state()(0), 0.026846595959540267024, kTol);
  EXPECT_NEAR(net.state()(1), 0.11090087450855143456, kTol);
}

TEST(Ctrnn, RungeKutta4StepFromZeroMatchesHandValues) {
  Ctrnn net(HandGenome(), Integrator::kRungeKutta4);
  net.Step(HandSensors(), 0.1);
  // h = 0.1, f(y) = (1/tau) (-y + W^T sigma(y - theta) + d), d = (0.4, 0.6) held over the step.
  // k1 = f(0, 0) = (0.8, 8.9)
  // y + h/2 k1 = (0.04, 0.445);  sigma(. - theta) = (0.75742476243373628862, 0.34217597863901298652)
  // k2 = (2 (-0.04 + 0.7574247624 - 3 * 0.3421759786 + 0.4),
  //       4 (-0.445 + 2 * 0.7574247624 + 0.5 * 0.3421759786 + 0.6))
  //    = (0.18179365303339465815, 7.363750056747916282)
  // y + h/2 k2 = (0.0090896826516697329075, 0.3681875028373958141)
  //   sigma(. - theta) = (0.75170043967509303898, 0.32510151801372171864)
  // k3 = (0.33461240596451630032, 7.5910565420786044927)
  // y + h k3 = (0.033461240596451630032, 0.75910565420786044927)
  //   sigma(. - theta) = (0.7562213585477943349, 0.4159293264285178078)
  // k4 = (-0.25005572266842143708, 6.2452069044079484977)
  // y = h/6 (k1 + 2 k2 + 2 k3 + k4) = (0.026379273255456674664, 0.75091366836768316745)
  EXPECT_NEAR(net.state()(0), 0.026379273255456674664, kTol);
  EXPECT_NEAR(net.state()(1), 0.75091366836768316745, kTol);
  // o = sigma(y - theta) = (0.75491342566529571156, 0.41394061068789146054)
  const Eigen::VectorXd o = net.Outputs();
  EXPECT_NEAR(o(0), 0.75491342566529571156, kTol);
  EXPECT_NEAR(o(1), 0.41394061068789146054, kTol);
}

TEST(Ctrnn, WeightFromJToIDirectionMatters) {
  // The hand network with w transposed gives k1 = (3.3, -6.1) instead of (0.8, 8.9).
  Genome swapped = HandGenome();
  std::swap(swapped.w(0, 1), swapped.w(1, 0));
  Ctrnn original(HandGenome(), Integrator::kForwardEuler);
  Ctrnn transposed(swapped, Integrator::kForwardEuler);
  original.Step(HandSensors(), 0.01);
  transposed.Step(HandSensors(), 0.01);
  EXPECT_NEAR(original.state()(0), 0.008, kTol);
  EXPECT_NEAR(original.state()(1), 0.089, kTol);
  EXPECT_NEAR(transposed.state()(0), 0.033, kTol);   // 0.01 * 3.3
  EXPECT_NEAR(transposed.state()(1), -0.061, kTol);  // 0.01 * -6.1
}

TEST(Ctrnn, OnlyTheWeightFromJToIDrivesNeuronI) {
  // A single nonzero weight w(0, 1) = 8 (from 0 to 1), theta = 0, no sensors: at y = 0,
  // k1 = ((0 + 0) / tau_0, (8 sigma(0)) / tau_1) = (0, 4 / 0.5) = (0, 8).
  Genome g(GenomeShape{2, 1});
  g.tau(0) = 0.5;
  g.tau(1) = 0.5;
  g.w(0, 1) = 8.0;
  Ctrnn net(g, Integrator::kForwardEuler);
  Eigen::VectorXd s(1);
  s << 0.0;
  net.Step(s, 0.01);
  EXPECT_EQ(net.state()(0), 0.0);
  EXPECT_NEAR(net.state()(1), 0.08, kTol);
}

TEST(Ctrnn, OnlyTheSensorWeightFromKToIDrivesNeuronI) {
  // n(1, 0) = 3 (from sensor 1 to neuron 0) with s = (0, 0.5) and w = 0, theta = 0, tau = 0.25:
  // k1 = (4 (3 * 0.5), 0) = (6, 0).
  Genome g(GenomeShape{2, 2});
  g.tau(0) = 0.25;
  g.tau(1) = 0.25;
  g.n(1, 0) = 3.0;
  Ctrnn net(g, Integrator::kForwardEuler);
  Eigen::VectorXd s(2);
  s << 0.0, 0.5;
  net.Step(s, 0.01);
  EXPECT_NEAR(net.state()(0), 0.06, kTol);
  EXPECT_EQ(net.state()(1), 0.0);
}

TEST(Ctrnn, AllSixSensorsDriveTheirOwnWeights) {
  // GenomeShape{2, 6}: w = 0, theta = 0, tau = 0.5 (1/tau = 2), s_k = 0.1 (k + 1),
  // n(k, 0) = k + 1:          d_0 = 0.1 (1 + 4 + 9 + 16 + 25 + 36) = 9.1
  // n(k, 1) = +1 / -1 (k even / odd): d_1 = 0.1 - 0.2 + 0.3 - 0.4 + 0.5 - 0.6 = -0.3
  // syn = (0 * 1/2 + 0 * 1/2, same) = 0, so k1 = 2 d = (18.2, -0.6) and y = 0.01 k1 = (0.182, -0.006).
  Genome g(GenomeShape{2, 6});
  g.tau(0) = 0.5;
  g.tau(1) = 0.5;
  Eigen::VectorXd s(6);
  for (int k = 0; k < 6; ++k) {
    g.n(k, 0) = k + 1;
    g.n(k, 1) = k % 2 == 0 ? 1.0 : -1.0;
    s(k) = 0.1 * (k + 1);
  }
  Ctrnn net(g, Integrator::kForwardEuler);
  net.Step(s, 0.01);
  EXPECT_NEAR(net.state()(0), 0.182, kTol);
  EXPECT_NEAR(net.state()(1), -0.006, kTol);
}

TEST(Ctrnn, LastSensorWeightOfTheStandardQuadrupedReachesOnlyTheLastNeuron) {
  // Only gene 208 = n(5, 10) is nonzero: sensor 5 drives neuron 10 alone. With tau = 0.25
  // (1/tau = 4), s_5 = 0.5 and n(5, 10) = 2: k1_10 = 4 (2 * 0.5) = 4, so y_10 = 0.01 * 4 = 0.04.
  const GenomeShape shape = GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard);
  Genome g(shape);
  for (int i = 0; i < shape.neurons; ++i) g.tau(i) = 0.25;
  g.n(5, 10) = 2.0;
  ASSERT_EQ(g.genes()[208], 2.0);
  Ctrnn net(g, Integrator::kForwardEuler);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(shape.sensors);
  s(5) = 0.5;
  net.Step(s, 0.01);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(net.state()(i), 0.0) << "neuron " << i;
  EXPECT_NEAR(net.state()(10), 0.04, kTol);
}

TEST(Ctrnn, OutputsStayInsideZeroOneUpToDoubleRounding) {
  // Paper ranges, the standard quadruped, sensors anywhere in [0, 1], a few hundred steps.
  // sigma(x) = 1 / (1 + e^-x) is strictly inside (0, 1), but in doubles it rounds to exactly 1 once
  // x > ~36.7 (e^-x < 2^-53), which these genomes reach often (|y| up to ~85). So: every output is
  // finite and in [0, 1], and strictly inside (0, 1) wherever |y_i - theta_i| < 30. Exactly 0 would
  // need y_i - theta_i < -709; |y| is bounded by sum |w| + sum |n s| <= 16 * 17 = 272 here.
  const GenomeShape shape = GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard);
  int unsaturated = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    const Genome genome = RandomGenome(shape, PaperRanges(), rng);
    for (Integrator integrator : {Integrator::kRungeKutta4, Integrator::kForwardEuler}) {
      Ctrnn net(genome, integrator);
      Eigen::VectorXd s(shape.sensors);
      for (int step = 0; step < 300; ++step) {
        for (int k = 0; k < shape.sensors; ++k) s(k) = rng.Uniform01();
        net.Step(s, 0.01);
        const Eigen::VectorXd o = net.Outputs();
        ASSERT_EQ(o.size(), shape.neurons);
        for (int i = 0; i < o.size(); ++i) {
          ASSERT_TRUE(std::isfinite(net.state()(i))) << "seed " << seed << " step " << step << " neuron " << i;
          ASSERT_GT(o(i), 0.0) << "seed " << seed << " step " << step << " neuron " << i;
          ASSERT_LE(o(i), 1.0) << "seed " << seed << " step " << step << " neuron " << i;
          if (std::abs(net.state()(i) - genome.theta(i)) < 30.0) {
            ++unsaturated;
            ASSERT_LT(o(i), 1.0) << "seed " << seed << " step " << step << " neuron " << i;
          }
        }
      }
    }
  }
  EXPECT_GT(unsaturated, 1000);  // the strict check did run
}

TEST(Ctrnn, OutputIsSigmaOfStateMinusTheta) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kCompact);
  Rng rng(4);
  const Genome genome = RandomGenome(shape, WideBiasRanges(), rng);
  Ctrnn net(genome, Integrator::kRungeKutta4);
  const Eigen::VectorXd s = Eigen::VectorXd::Constant(shape.sensors, 0.5);
  for (int step = 0; step < 20; ++step) net.Step(s, 0.01);
  const Eigen::VectorXd o = net.Outputs();
  for (int i = 0; i < shape.neurons; ++i) {
    EXPECT_NEAR(o(i), 1.0 / (1.0 + std::exp(-(net.state()(i) - genome.theta(i)))), 1e-15) << "neuron " << i;
  }
}

TEST(Ctrnn, StateIsDeterministic) {
  const GenomeShape shape = GenomeShape::For(Morphology::kHexapod, NeuronLayout::kStandard);
  Rng rng(5);
  const Genome genome = RandomGenome(shape, PaperRanges(), rng);
  Ctrnn a(genome, Integrator::kRungeKutta4), b(genome, Integrator::kRungeKutta4);
  const Eigen::VectorXd s = Eigen::VectorXd::Constant(shape.sensors, 0.3);
  for (int step = 0; step < 50; ++step) {
    a.Step(s, 0.01);
    b.Step(s, 0.01);
  }
  for (int i = 0; i < shape.neurons; ++i) EXPECT_EQ(a.state()(i), b.state()(i));
}

// Max |y_rk4 - y_euler| after integrating `genome` to time `t` with steps of `h`.
double EulerRk4Gap(const Genome& genome, const Eigen::VectorXd& s, double t, int steps) {
  Ctrnn rk4(genome, Integrator::kRungeKutta4);
  Ctrnn euler(genome, Integrator::kForwardEuler);
  const double h = t / steps;
  for (int i = 0; i < steps; ++i) {
    rk4.Step(s, h);
    euler.Step(s, h);
  }
  return (rk4.state() - euler.state()).cwiseAbs().maxCoeff();
}

TEST(Ctrnn, RungeKutta4AndEulerConvergeAsStepShrinks) {
  const GenomeShape shape = GenomeShape::For(Morphology::kQuadruped, NeuronLayout::kStandard);
  Rng rng(21);
  const Genome genome = RandomGenome(shape, PaperRanges(), rng);
  Eigen::VectorXd s(shape.sensors);
  s << 1, 0, 0.3, 0.6, 0.9, 0.5;
  const double gap_coarse = EulerRk4Gap(genome, s, 0.5, 50);    // h = 0.01
  const double gap_fine = EulerRk4Gap(genome, s, 0.5, 500);     // h = 0.001
  const double gap_finest = EulerRk4Gap(genome, s, 0.5, 5000);  // h = 0.0001
  EXPECT_GT(gap_coarse, 0.0);                                   // they are different methods
  // Euler is first order: the gap shrinks about tenfold per tenfold smaller step.
  EXPECT_LT(gap_fine, gap_coarse / 5);
  EXPECT_LT(gap_finest, gap_fine / 5);
  EXPECT_LT(gap_finest, 1e-2);
}

TEST(Ctrnn, RungeKutta4IsFourthOrderOnTheHandNetwork) {
  // Halving the step of RK4 shrinks its error about sixteenfold; the reference is h = 1e-4.
  const Genome genome = HandGenome();
  auto run = [&](int steps) {
    Ctrnn net(genome, Integrator::kRungeKutta4);
    for (int i = 0; i < steps; ++i) net.Step(HandSensors(), 1.0 / steps);
    return Eigen::VectorXd(net.state());
  };
  const Eigen::VectorXd reference = run(10000);
  const double e10 = (run(10) - reference).cwiseAbs().maxCoeff();
  const double e20 = (run(20) - reference).cwiseAbs().maxCoeff();
  EXPECT_GT(e10, 0.0);
  EXPECT_GT(e10 / e20, 10.0);
  EXPECT_LT(e10 / e20, 24.0);
}

TEST(Ctrnn, ParseIntegratorKnowsRk4AndEuler) {
  const Result<Integrator> rk4 = ParseIntegrator("rk4");
  ASSERT_TRUE(rk4.ok()) << rk4.status().message();
  EXPECT_EQ(rk4.value(), Integrator::kRungeKutta4);
  const Result<Integrator> euler = ParseIntegrator("euler");
  ASSERT_TRUE(euler.ok()) << euler.status().message();
  EXPECT_EQ(euler.value(), Integrator::kForwardEuler);
}

TEST(Ctrnn, IntegratorNameRoundTrips) {
  EXPECT_EQ(IntegratorName(Integrator::kRungeKutta4), "rk4");
  EXPECT_EQ(IntegratorName(Integrator::kForwardEuler), "euler");
  for (Integrator integrator : {Integrator::kRungeKutta4, Integrator::kForwardEuler}) {
    const Result<Integrator> parsed = ParseIntegrator(IntegratorName(integrator));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(parsed.value(), integrator);
  }
}

TEST(Ctrnn, ParseIntegratorRefusesAnUnknownNameNamingIt) {
  for (const char* bad : {"runge-kutta", "RK4", "", "euler "}) {
    const Result<Integrator> parsed = ParseIntegrator(bad);
    ASSERT_FALSE(parsed.ok()) << "'" << bad << "'";
    EXPECT_EQ(parsed.status().code(), Status::Code::kInvalidArgument);
    std::string quoted = "'";
    quoted += bad;
    quoted += "'";
    EXPECT_TRUE(HasSubstr(parsed.status().message(), quoted));
  }
}

}  // namespace
}  // namespace chainlab
