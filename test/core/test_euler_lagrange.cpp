// The Euler-Lagrange form (eqs. 13-20, corrected) against the Newton-Euler form
// (eqs. 9-12), its structure (J, C), the paper's misprinted equations (12), (19),
// (20) against the corrected ones, and the simulator running it, also through the
// singularity at theta = 90 deg.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "quadcopter_sim/dynamics.h"
#include "quadcopter_sim/euler_lagrange.h"
#include "quadcopter_sim/newton_euler.h"
#include "quadcopter_sim/rotation.h"
#include "quadcopter_sim/simulator.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kRoundOff;
using test::kSeed;

/// The two forms are the same equations, evaluated differently: their angular
/// accelerations agree to round-off amplified by the conditioning of J
/// (~1 / cos^2(theta) <= 33 for |theta| < 80 deg), far below this.
constexpr double kAgreement = 1e-9;
/// Two evaluations of the same formula (or of the same algebra written out
/// differently) agree to this, relative.
constexpr double kSameAlgebra = 1e-12;
/// A misprint changes the result by at least this, relative, at most states.
constexpr double kMisprintVisible = 1e-3;
/// Central differences with this step are accurate to ~step^2 relative.
constexpr double kDiffStep = 1e-5;
constexpr double kDiffTolerance = 1e-7;
/// Random attitudes keep |theta| below this, away from the singularity.
constexpr double kMaxPitch = 80.0 * M_PI / 180.0;
constexpr int kSamples = 1000;

Eigen::Vector3d randomAngles(std::mt19937* rng, double max_pitch)
{
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), pitch(-max_pitch, max_pitch);
  return Eigen::Vector3d(angle(*rng), pitch(*rng), angle(*rng));
}

Eigen::Vector4d randomRotorSpeeds(std::mt19937* rng)
{
  std::uniform_real_distribution<double> u(300.0, 900.0);
  return Eigen::Vector4d(u(*rng), u(*rng), u(*rng), u(*rng));
}

Eigen::Vector4d randomRotorAccelerations(std::mt19937* rng)
{
  std::uniform_real_distribution<double> u(-5000.0, 5000.0);  // [rad/s^2], a motor lag of ~0.05 s
  return Eigen::Vector4d(u(*rng), u(*rng), u(*rng), u(*rng));
}

double relative(const Eigen::Vector3d& value, const Eigen::Vector3d& reference)
{
  return (value - reference).norm() / std::max(reference.norm(), 1e-300);
}

/// Table 1, and a body with three different principal moments (Table 1 has
/// I_xx = I_yy, which hides the terms in I_xx - I_yy).
std::vector<Parameters> vehicles()
{
  Parameters table1;
  Parameters asymmetric;
  asymmetric.inertia = Eigen::Vector3d(3e-3, 5e-3, 7e-3);
  asymmetric.gyro_rotor_inertia = 1e-4;
  return { table1, asymmetric };
}

// ---------------------------------------------------------------------------
// Structure of the Lagrangian form

TEST(EulerLagrange, InertiaMatrixIsWTransposeIWAndPositiveDefinite)
{
  std::mt19937 rng(kSeed + 100);
  for (const Parameters& p : vehicles())
  {
    const Eigen::Matrix3d I = p.inertia.asDiagonal();
    const double scale = p.inertia.maxCoeff();
    for (int i = 0; i < kSamples; ++i)
    {
      const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
      const Eigen::Matrix3d W = eulerRateToBodyRate(eta);
      const Eigen::Matrix3d J = eulerInertiaMatrix(p.inertia, eta);
      ASSERT_LT((J - W.transpose() * I * W).cwiseAbs().maxCoeff(), kRoundOff * scale);  // eq. (16)
      ASSERT_EQ(J, J.transpose());
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
      ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << eta.transpose();
      // det J = det(W)^2 det(I) = cos^2(theta) I_xx I_yy I_zz: zero only at the singularity.
      const double det = p.inertia.prod() * std::pow(std::cos(eta.y()), 2);
      ASSERT_NEAR(J.determinant(), det, kAgreement * det);
      // eq. (17), corrected: the rotational energy is quadratic in d(eta)/dt, not in its derivative.
      const Eigen::Vector3d eta_dot = test::randomVector(&rng, 3.0);
      const Eigen::Vector3d nu = W * eta_dot;
      const double energy = 0.5 * nu.dot(p.inertia.cwiseProduct(nu));
      ASSERT_NEAR(rotationalEnergy(p.inertia, eta, eta_dot), energy, kSameAlgebra * energy);
    }
  }
}

TEST(EulerLagrange, InertiaMatrixPartialsMatchFiniteDifferences)
{
  std::mt19937 rng(kSeed + 101);
  for (const Parameters& p : vehicles())
  {
    const double scale = p.inertia.maxCoeff();
    for (int i = 0; i < 200; ++i)
    {
      const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
      const InertiaMatrixPartials d = eulerInertiaMatrixPartials(p.inertia, eta);
      for (int k = 0; k < 3; ++k)
      {
        const Eigen::Vector3d step = kDiffStep * Eigen::Vector3d::Unit(k);
        const Eigen::Matrix3d numeric =
            (eulerInertiaMatrix(p.inertia, eta + step) - eulerInertiaMatrix(p.inertia, eta - step)) / (2 * kDiffStep);
        const Eigen::Matrix3d analytic = k == 0 ? d.d_phi : (k == 1 ? d.d_theta : Eigen::Matrix3d::Zero());
        ASSERT_LT((numeric - analytic).cwiseAbs().maxCoeff(), kDiffTolerance * scale) << k;
      }
    }
  }
}

TEST(EulerLagrange, CoriolisTermIsTheLagrangianOne)
{
  // eq. (18): C eta_dot = J_dot eta_dot - (1/2) d/d(eta) (eta_dot^T J eta_dot), with J_dot
  // and the gradient by central differences.
  std::mt19937 rng(kSeed + 102);
  for (const Parameters& p : vehicles())
  {
    for (int i = 0; i < 200; ++i)
    {
      const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
      const Eigen::Vector3d eta_dot = test::randomVector(&rng, 3.0);
      const Eigen::Matrix3d J_dot = (eulerInertiaMatrix(p.inertia, eta + kDiffStep * eta_dot) -
                                     eulerInertiaMatrix(p.inertia, eta - kDiffStep * eta_dot)) /
                                    (2 * kDiffStep);
      Eigen::Vector3d gradient;
      for (int k = 0; k < 3; ++k)
      {
        const Eigen::Vector3d step = kDiffStep * Eigen::Vector3d::Unit(k);
        gradient[k] =
            (rotationalEnergy(p.inertia, eta + step, eta_dot) - rotationalEnergy(p.inertia, eta - step, eta_dot)) /
            (2 * kDiffStep);  // (1/2) d/d(eta) (eta_dot^T J eta_dot)
      }
      const Eigen::Vector3d lagrangian = J_dot * eta_dot - gradient;
      const Eigen::Matrix3d C = coriolisMatrix(p.inertia, eta, eta_dot);
      const double scale = p.inertia.maxCoeff() * eta_dot.squaredNorm();
      ASSERT_LT((C * eta_dot - lagrangian).norm(), kDiffTolerance * scale);
      ASSERT_LT((coriolisVector(p.inertia, eta, eta_dot) - C * eta_dot).norm(), kSameAlgebra * scale);
      ASSERT_LT((eulerInertiaMatrixDerivative(p.inertia, eta, eta_dot) - J_dot).cwiseAbs().maxCoeff(),
                kDiffTolerance * p.inertia.maxCoeff() * eta_dot.norm());
    }
  }
}

TEST(EulerLagrange, JdotMinusTwoCIsSkewSymmetric)
{
  // The property that makes C the Christoffel-symbol Coriolis matrix of J: x^T (J_dot - 2 C) x = 0.
  std::mt19937 rng(kSeed + 103);
  for (const Parameters& p : vehicles())
  {
    for (int i = 0; i < kSamples; ++i)
    {
      const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
      const Eigen::Vector3d eta_dot = test::randomVector(&rng, 3.0);
      const double scale = p.inertia.maxCoeff() * eta_dot.norm();
      const Eigen::Matrix3d C = coriolisMatrix(p.inertia, eta, eta_dot);
      // J_dot by central differences along eta + t eta_dot, and analytically.
      const Eigen::Matrix3d J_dot_numeric = (eulerInertiaMatrix(p.inertia, eta + kDiffStep * eta_dot) -
                                             eulerInertiaMatrix(p.inertia, eta - kDiffStep * eta_dot)) /
                                            (2 * kDiffStep);
      const Eigen::Matrix3d N_numeric = J_dot_numeric - 2 * C;
      ASSERT_LT((N_numeric + N_numeric.transpose()).cwiseAbs().maxCoeff(), kDiffTolerance * scale);
      const Eigen::Matrix3d N = eulerInertiaMatrixDerivative(p.inertia, eta, eta_dot) - 2 * C;
      ASSERT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), kRoundOff * scale);
    }
  }
}

// ---------------------------------------------------------------------------
// Equivalence with Newton-Euler

TEST(EulerLagrange, AngularAccelerationEqualsNewtonEuler)
{
  // eq. (20), corrected, against eq. (11) mapped by eq. (12):
  // eta_ddot = d/dt(W^-1) nu + W^-1 nu_dot, and back: nu_dot = W (eta_ddot - d/dt(W^-1) nu).
  std::mt19937 rng(kSeed + 104);
  double worst = 0.0, worst_back = 0.0;
  for (const Parameters& p : vehicles())
  {
    ASSERT_GT(p.gyro_rotor_inertia, 0.0);  // the gyroscopic term is on
    for (bool motor_lag : { false, true })
    {
      for (int i = 0; i < kSamples; ++i)
      {
        const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
        const Eigen::Vector3d nu = test::randomVector(&rng, 4.0);
        const Eigen::Vector4d w = randomRotorSpeeds(&rng);
        const Eigen::Vector4d w_dot = motor_lag ? randomRotorAccelerations(&rng) : Eigen::Vector4d::Zero();
        const Eigen::Vector3d external_torque = test::randomVector(&rng, 0.01);
        const RotorWrench wrench = rotorWrench(p, w, w_dot);

        const Eigen::Vector3d nu_dot = bodyAngularAcceleration(p, nu, wrench, external_torque);  // eq. (11)
        const Eigen::Vector3d eta_ddot_ne = eulerAccelerations(eta, nu, nu_dot);                 // eq. (12)
        const Eigen::Vector3d eta_dot = eulerRates(eta, nu);                                     // eq. (4)
        const Eigen::Vector3d eta_ddot_el = eulerAngularAcceleration(p, eta, eta_dot, wrench, external_torque);
        const double error = relative(eta_ddot_el, eta_ddot_ne);
        ASSERT_LT(error, kAgreement) << "eta " << eta.transpose() << " nu " << nu.transpose();
        worst = std::max(worst, error);

        const Eigen::Vector3d nu_dot_el =
            eulerRateToBodyRate(eta) * (eta_ddot_el - bodyRateToEulerRateDerivative(eta, eta_dot) * nu);
        const double error_back = relative(nu_dot_el, nu_dot);
        ASSERT_LT(error_back, kAgreement);
        worst_back = std::max(worst_back, error_back);
      }
    }
  }
  std::printf("[ measured ] eta_ddot EL vs NE: worst relative error %.2e; nu_dot mapped back: %.2e\n", worst,
              worst_back);
}

TEST(EulerLagrange, ModelsFastPathIsTheMatrixForm)
{
  // eulerAngularAcceleration() (scalar code) equals J^-1 (tau_eta - C eta_dot) built from
  // the matrix functions and solved by LU.
  std::mt19937 rng(kSeed + 105);
  for (const Parameters& p : vehicles())
  {
    for (int i = 0; i < kSamples; ++i)
    {
      const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
      const Eigen::Vector3d eta_dot = test::randomVector(&rng, 4.0);
      const RotorWrench wrench = rotorWrench(p, randomRotorSpeeds(&rng), randomRotorAccelerations(&rng));
      const Eigen::Vector3d external_torque = test::randomVector(&rng, 0.01);
      const Eigen::Vector3d rhs = generalizedTorque(p, eta, eta_dot, wrench, external_torque) -
                                  coriolisMatrix(p.inertia, eta, eta_dot) * eta_dot;
      const Eigen::Vector3d matrix_form = eulerInertiaMatrix(p.inertia, eta).partialPivLu().solve(rhs);
      ASSERT_LT(relative(eulerAngularAcceleration(p, eta, eta_dot, wrench, external_torque), matrix_form), kAgreement);
    }
  }
}

State randomState(std::mt19937* rng, double max_pitch)
{
  State s;
  s.position = test::randomVector(rng, 10.0);
  s.velocity = test::randomVector(rng, 3.0);
  s.orientation = quaternionFromEuler(randomAngles(rng, max_pitch));
  s.body_rates = test::randomVector(rng, 4.0);
  s.rotor_speeds = randomRotorSpeeds(rng);
  return s;
}

TEST(EulerLagrange, ModelDerivativeEqualsNewtonEuler)
{
  // The whole 12-state derivative against the 13-state one: same linear acceleration
  // (eq. 15 = eq. 10 with drag, wind and external force), eta_dot = W^-1 nu (eq. 4),
  // eta_ddot of eq. (12); and no acceleration while resting.
  std::mt19937 rng(kSeed + 106);
  for (const Parameters& p : vehicles())
  {
    for (int i = 0; i < kSamples; ++i)
    {
      Disturbance disturbance;
      disturbance.wind_velocity = test::randomVector(&rng, 5.0);
      disturbance.force_world = test::randomVector(&rng, 1.0);
      disturbance.torque_body = test::randomVector(&rng, 0.01);
      const State s = randomState(&rng, kMaxPitch);
      const Eigen::Vector4d w_dot = randomRotorAccelerations(&rng);
      const EulerLagrangeModel el { p, disturbance };
      const NewtonEulerModel ne { p, disturbance };
      const EulerLagrangeModel::Vector x = el.pack(s);
      const EulerLagrangeModel::Vector dx = el.derivative(x, s.rotor_speeds, w_dot, false);
      const NewtonEulerModel::Vector dx_ne = ne.derivative(NewtonEulerModel::pack(s), s.rotor_speeds, w_dot, false);
      const Eigen::Vector3d eta = x.segment<3>(6);
      ASSERT_EQ(dx.segment<3>(0), s.velocity);
      ASSERT_LT(relative(dx.segment<3>(3), dx_ne.segment<3>(3)), kSameAlgebra);
      ASSERT_LT(relative(dx.segment<3>(6), eulerRates(eta, s.body_rates)), kSameAlgebra);
      ASSERT_LT(relative(dx.segment<3>(9), eulerAccelerations(eta, s.body_rates, dx_ne.segment<3>(10))), kAgreement);

      const EulerLagrangeModel::Vector rest = el.derivative(x, s.rotor_speeds, w_dot, true);
      ASSERT_EQ(rest.segment<3>(3), Eigen::Vector3d::Zero());
      ASSERT_EQ(rest.segment<3>(9), Eigen::Vector3d::Zero());
    }
  }
}

TEST(EulerLagrange, CachedSinesAndCosinesChangeNothing)
{
  // pack() keeps the sines and cosines of the start of a step; the stages near it use
  // the addition formulas, the others sin and cos. Both give the derivative of a model
  // without the cache, to round-off.
  std::mt19937 rng(kSeed + 107);
  const Parameters p;
  const Disturbance disturbance;
  constexpr double kSeries = euler_lagrange_detail::kSmallAngle;
  for (double offset : { 0.0, 1e-4, 0.5 * kSeries, kSeries, 1.1 * kSeries, 0.3, 2.0 })  // within and beyond it
  {
    for (int i = 0; i < 200; ++i)
    {
      const State s = randomState(&rng, kMaxPitch);
      const EulerLagrangeModel cached { p, disturbance };
      EulerLagrangeModel::Vector x = cached.pack(s);
      x.segment<3>(6) += offset * Eigen::Vector3d(1.0, -1.0, 1.0);
      const EulerLagrangeModel fresh { p, disturbance };
      const EulerLagrangeModel::Vector a = cached.derivative(x, s.rotor_speeds, Eigen::Vector4d::Zero(), false);
      const EulerLagrangeModel::Vector b = fresh.derivative(x, s.rotor_speeds, Eigen::Vector4d::Zero(), false);
      ASSERT_LT((a - b).norm(), kSameAlgebra * b.norm()) << offset;
      State u = s, v = s;
      cached.unpack(x, &u);
      fresh.unpack(x, &v);
      ASSERT_LT(u.orientation.angularDistance(v.orientation), kRoundOff);
      ASSERT_LT((u.body_rates - v.body_rates).norm(), kRoundOff * (1 + v.body_rates.norm()));
    }
  }
  // The series themselves: a few units in the last place of sin and cos.
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), increment(-kSeries, kSeries);
  double worst = 0.0;
  for (int i = 0; i < 100000; ++i)
  {
    const double a = angle(rng), d = increment(rng);
    double s = 0.0, c = 0.0;
    euler_lagrange_detail::addSmallAngle(std::sin(a), std::cos(a), d, &s, &c);
    worst = std::max({ worst, std::abs(s - std::sin(a + d)), std::abs(c - std::cos(a + d)) });
  }
  EXPECT_LT(worst, 5e-16);
}

TEST(EulerLagrange, PackAndUnpackConvertBetweenQuaternionAndEulerAngles)
{
  std::mt19937 rng(kSeed + 108);
  const Parameters p;
  const Disturbance disturbance;
  for (int i = 0; i < kSamples; ++i)
  {
    const State s = randomState(&rng, 1.55);
    const EulerLagrangeModel model { p, disturbance };
    const EulerLagrangeModel::Vector x = model.pack(s);
    const Eigen::Vector3d eta = eulerFromQuaternion(s.orientation);
    ASSERT_LT((x.segment<3>(6) - eta).norm(), kRoundOff);
    ASSERT_LT((x.segment<3>(9) - eulerRates(eta, s.body_rates)).norm(), 1e-10);  // up to 1 / cos(theta) = 50
    State back;
    back.orientation = s.orientation;  // the quaternion of the previous step: fixes the sign
    model.unpack(x, &back);
    ASSERT_EQ(back.position, s.position);
    ASSERT_EQ(back.velocity, s.velocity);
    ASSERT_LT((back.orientation.coeffs() - s.orientation.coeffs()).norm(), kRoundOff);  // same sign too
    ASSERT_NEAR(back.orientation.norm(), 1.0, kRoundOff);
    ASSERT_LT((back.body_rates - s.body_rates).norm(), 1e-10);
    ASSERT_LT(back.orientation.angularDistance(quaternionFromEuler(x.segment<3>(6))), kRoundOff);
    // Against the opposite sign, unpack returns the opposite sign: the quaternion stays continuous.
    back.orientation.coeffs() = -s.orientation.coeffs();
    model.unpack(x, &back);
    ASSERT_LT((back.orientation.coeffs() + s.orientation.coeffs()).norm(), kRoundOff);
  }
}

// ---------------------------------------------------------------------------
// The paper's misprints of eqs. (12), (19) and (20)

TEST(LuukkonenErrata, PrintedCoriolisMatrixOfEquation19IsWrongInC21AndC32)
{
  // As printed, eq. (19) does not give the Coriolis vector of J = W^T I W; with C21 and C32
  // corrected (and the other seven entries as printed) it does. The corrected printed
  // matrix and the Christoffel one differ by a skew-symmetric S with S eta_dot = 0.
  std::mt19937 rng(kSeed + 109);
  const Parameters p;  // Table 1; the misprinted terms carry I_yy - I_zz != 0
  int visible = 0, visible_in_motion = 0;
  double worst_corrected = 0.0, median_printed = 0.0;
  std::vector<double> printed_errors;
  for (int i = 0; i < kSamples; ++i)
  {
    const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
    const Eigen::Vector3d eta_dot = test::randomVector(&rng, 3.0);
    const Eigen::Vector3d reference = coriolisVector(p.inertia, eta, eta_dot);
    const Eigen::Matrix3d printed = luukkonen::printedCoriolisMatrix(p.inertia, eta, eta_dot, luukkonen::Form::kAsPrinted);
    const Eigen::Matrix3d corrected = luukkonen::printedCoriolisMatrix(p.inertia, eta, eta_dot, luukkonen::Form::kCorrected);
    // Only C21 and C32 differ between the two.
    Eigen::Matrix3d changed = (printed - corrected).cwiseAbs();
    changed(1, 0) = changed(2, 1) = 0.0;
    ASSERT_EQ(changed.maxCoeff(), 0.0);

    const double corrected_error = relative(corrected * eta_dot, reference);
    ASSERT_LT(corrected_error, kSameAlgebra);
    worst_corrected = std::max(worst_corrected, corrected_error);
    const Eigen::Matrix3d S = corrected - coriolisMatrix(p.inertia, eta, eta_dot);
    ASSERT_LT((S + S.transpose()).cwiseAbs().maxCoeff(), kRoundOff * p.inertia.maxCoeff() * eta_dot.norm());
    const Eigen::Matrix3d N = eulerInertiaMatrixDerivative(p.inertia, eta, eta_dot) - 2 * corrected;
    ASSERT_LT((N + N.transpose()).cwiseAbs().maxCoeff(), kRoundOff * p.inertia.maxCoeff() * eta_dot.norm());

    const double printed_error = relative(printed * eta_dot, reference);
    printed_errors.push_back(printed_error);
    if (printed_error > kMisprintVisible)
      ++visible;

    // In eq. (20) with the corrected generalized torque, against Newton-Euler (eqs. 11-12).
    const Eigen::Vector3d nu = eulerRateToBodyRate(eta) * eta_dot;
    const RotorWrench wrench = rotorWrench(p, randomRotorSpeeds(&rng), Eigen::Vector4d::Zero());
    const Eigen::Vector3d ne =
        eulerAccelerations(eta, nu, bodyAngularAcceleration(p, nu, wrench, Eigen::Vector3d::Zero()));
    const Eigen::Vector3d tau_eta = generalizedTorque(p, eta, eta_dot, wrench, Eigen::Vector3d::Zero());
    const Eigen::Matrix3d J = eulerInertiaMatrix(p.inertia, eta);
    ASSERT_LT(relative(J.partialPivLu().solve(tau_eta - corrected * eta_dot), ne), kAgreement);
    if (relative(J.partialPivLu().solve(tau_eta - printed * eta_dot), ne) > kMisprintVisible)
      ++visible_in_motion;
  }
  EXPECT_GT(visible_in_motion, kSamples * 3 / 4);
  std::nth_element(printed_errors.begin(), printed_errors.begin() + kSamples / 2, printed_errors.end());
  median_printed = printed_errors[kSamples / 2];
  EXPECT_GT(visible, kSamples * 9 / 10);
  std::printf(
      "[ measured ] C eta_dot of eq. (19): printed, median relative error %.2e (%d of %d above %.0e; "
      "eta_ddot against Newton-Euler: %d); C21, C32 corrected, worst %.2e\n",
      median_printed, visible, kSamples, kMisprintVisible, visible_in_motion, worst_corrected);
}

TEST(LuukkonenErrata, PrintedDerivativeOfEquation12IsWrongInEntries13And32)
{
  // eq. (12) as printed against the derivative of W^-1 by central differences, and the
  // eta_ddot each gives against the Euler-Lagrange eta_ddot.
  std::mt19937 rng(kSeed + 110);
  const Parameters p;
  int visible = 0;
  for (int i = 0; i < kSamples; ++i)
  {
    const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
    const Eigen::Vector3d nu = test::randomVector(&rng, 3.0);
    const Eigen::Vector3d eta_dot = eulerRates(eta, nu);
    const Eigen::Matrix3d numeric =
        (bodyRateToEulerRate(eta + kDiffStep * eta_dot) - bodyRateToEulerRate(eta - kDiffStep * eta_dot)) /
        (2 * kDiffStep);
    const Eigen::Matrix3d corrected = bodyRateToEulerRateDerivative(eta, eta_dot);
    const Eigen::Matrix3d printed = luukkonen::printedBodyRateToEulerRateDerivative(eta, eta_dot);
    const double scale = 1.0 + numeric.cwiseAbs().maxCoeff();
    ASSERT_LT((corrected - numeric).cwiseAbs().maxCoeff(), 1e-6 * scale);
    Eigen::Matrix3d others = (printed - corrected).cwiseAbs();
    const double e13 = others(0, 2), e32 = others(2, 1);
    others(0, 2) = others(2, 1) = 0.0;
    ASSERT_LT(others.maxCoeff(), kRoundOff * scale);  // the other seven entries are right

    const RotorWrench wrench = rotorWrench(p, randomRotorSpeeds(&rng), Eigen::Vector4d::Zero());
    const Eigen::Vector3d nu_dot = bodyAngularAcceleration(p, nu, wrench, Eigen::Vector3d::Zero());
    const Eigen::Vector3d el = eulerAngularAcceleration(p, eta, eta_dot, wrench, Eigen::Vector3d::Zero());
    const Eigen::Vector3d W_inv_nu_dot = bodyRateToEulerRate(eta) * nu_dot;
    ASSERT_LT(relative(corrected * nu + W_inv_nu_dot, el), kAgreement);
    if (relative(printed * nu + W_inv_nu_dot, el) > kMisprintVisible && e13 > 1e-3 * scale && e32 > 1e-3 * scale)
      ++visible;
  }
  EXPECT_GT(visible, kSamples * 9 / 10);
  std::printf("[ measured ] eq. (12) as printed: (1,3), (3,2) and eta_ddot wrong by > %.0e at %d of %d states\n",
              kMisprintVisible, visible, kSamples);
}

TEST(LuukkonenErrata, Equation20NeedsTheGeneralizedTorqueWithTheGyroscopicTerm)
{
  // As printed, eq. (20) is eta_ddot = J^-1 (tau_B - C eta_dot). The generalized torque is
  // W^T tau, and tau includes the rotors' gyroscopic torque of eq. (11).
  std::mt19937 rng(kSeed + 111);
  const Parameters p;
  int tau_b_visible = 0, gyro_visible = 0, printed_visible = 0;
  for (int i = 0; i < kSamples; ++i)
  {
    const Eigen::Vector3d eta = randomAngles(&rng, kMaxPitch);
    const Eigen::Vector3d nu = test::randomVector(&rng, 3.0);
    const Eigen::Vector3d eta_dot = eulerRates(eta, nu);
    const RotorWrench wrench = rotorWrench(p, randomRotorSpeeds(&rng), Eigen::Vector4d::Zero());
    const Eigen::Vector3d ne =
        eulerAccelerations(eta, nu, bodyAngularAcceleration(p, nu, wrench, Eigen::Vector3d::Zero()));
    const Eigen::Matrix3d J = eulerInertiaMatrix(p.inertia, eta);
    const Eigen::Vector3d C_eta_dot = coriolisVector(p.inertia, eta, eta_dot);
    const Eigen::Matrix3d W = eulerRateToBodyRate(eta);
    const Eigen::Vector3d gyro =
        p.gyro_rotor_inertia * wrench.net_spin * nu.cross(Eigen::Vector3d::UnitZ());  // eq. (11)

    const Eigen::Vector3d with_tau_b = J.partialPivLu().solve(wrench.torque - C_eta_dot);
    const Eigen::Vector3d without_gyro = J.partialPivLu().solve(W.transpose() * wrench.torque - C_eta_dot);
    const Eigen::Vector3d corrected = J.partialPivLu().solve(W.transpose() * (wrench.torque - gyro) - C_eta_dot);
    const Eigen::Vector3d as_printed = J.partialPivLu().solve(
        wrench.torque - luukkonen::printedCoriolisMatrix(p.inertia, eta, eta_dot, luukkonen::Form::kAsPrinted) * eta_dot);
    ASSERT_LT(relative(corrected, ne), kAgreement);
    ASSERT_LT(relative(eulerAngularAcceleration(p, eta, eta_dot, wrench, Eigen::Vector3d::Zero()), ne), kAgreement);
    tau_b_visible += relative(with_tau_b, ne) > kMisprintVisible;
    gyro_visible += relative(without_gyro, ne) > kMisprintVisible;
    printed_visible += relative(as_printed, ne) > kMisprintVisible;
  }
  EXPECT_GT(tau_b_visible, kSamples * 9 / 10);
  EXPECT_GT(gyro_visible, kSamples / 2);
  EXPECT_GT(printed_visible, kSamples * 9 / 10);
  std::printf(
      "[ measured ] eq. (20) off by > %.0e: with tau_B %d, without the gyroscopic term %d, as printed %d "
      "of %d states\n",
      kMisprintVisible, tau_b_visible, gyro_visible, printed_visible, kSamples);
}

// ---------------------------------------------------------------------------
// The simulator with the Euler-Lagrange model

SimulatorOptions eulerLagrange(double dt = 1e-3)
{
  SimulatorOptions options;
  options.time_step = dt;
  options.model = DynamicsModel::kEulerLagrange;
  return options;
}

SimulatorOptions newtonEuler(double dt = 1e-3)
{
  SimulatorOptions options;
  options.time_step = dt;
  options.model = DynamicsModel::kNewtonEuler;
  return options;
}

void run(Simulator* sim, double duration)
{
  const auto steps = static_cast<long>(std::llround(duration / sim->options().time_step));
  for (long i = 0; i < steps; ++i)
    sim->step();
}

/// Position, velocity, attitude and body-rate difference, summed.
double difference(const State& a, const State& b)
{
  return (a.position - b.position).norm() + (a.velocity - b.velocity).norm() +
         a.orientation.angularDistance(b.orientation) + (a.body_rates - b.body_rates).norm();
}

TEST(EulerLagrangeSimulator, IsAccepted)
{
  const Simulator sim(Parameters(), eulerLagrange());
  EXPECT_EQ(sim.options().model, DynamicsModel::kEulerLagrange);
  EXPECT_EQ(sim.singularSteps(), 0u);
}

TEST(EulerLagrangeSimulator, HoverHoldsItsPositionAndHeading)
{
  Parameters p;
  p.ground_enabled = false;
  for (double yaw : { 0.0, 2.5 })
  {
    Simulator sim(p, eulerLagrange());
    State s;
    s.position = Eigen::Vector3d(1, 2, 1);
    s.orientation = quaternionFromEuler(Eigen::Vector3d(0, 0, yaw));
    s.rotor_speeds.setConstant(p.hoverRotorSpeed());
    ASSERT_TRUE(sim.setState(s));
    sim.setCommand(s.rotor_speeds);
    run(&sim, 5.0);
    EXPECT_LT((sim.state().position - s.position).norm(), 1e-9);
    EXPECT_LT(sim.state().velocity.norm(), 1e-10);
    EXPECT_LT(sim.state().body_rates.norm(), kRoundOff);
    EXPECT_LT(sim.state().orientation.angularDistance(s.orientation), kRoundOff);
    EXPECT_EQ(sim.singularSteps(), 0u);
    EXPECT_EQ(sim.numericalFailures(), 0u);
  }
}

TEST(EulerLagrangeSimulator, FreeFallWithoutDrag)
{
  Parameters p;
  p.linear_drag.setZero();
  p.ground_enabled = false;
  Simulator sim(p, eulerLagrange());
  State s;
  s.position.z() = 10.0;
  s.orientation = quaternionFromEuler(Eigen::Vector3d(0.4, -0.7, 1.2));  // attitude is irrelevant without thrust
  ASSERT_TRUE(sim.setState(s));
  for (int k = 1; k <= 20; ++k)
  {
    run(&sim, 0.1);
    const double t = 0.1 * k;
    ASSERT_NEAR(sim.state().position.z(), 10.0 - 0.5 * p.gravity * t * t, 1e-9) << t;
    ASSERT_NEAR(sim.state().velocity.z(), -p.gravity * t, 1e-9) << t;
    ASSERT_LT(sim.state().orientation.angularDistance(s.orientation), kRoundOff);
    ASSERT_LT(sim.specificForce().norm(), kRoundOff);
  }
}

TEST(EulerLagrangeSimulator, RestsOnAndLandsOnTheGroundLikeNewtonEuler)
{
  Parameters p;
  {
    Simulator sim(p, eulerLagrange());
    const double below_hover = 0.9 * p.hoverRotorSpeed();
    sim.setCommand(Eigen::Vector4d(below_hover, below_hover * 0.95, below_hover, below_hover * 1.05));
    for (int i = 0; i < 2000; ++i)
    {
      sim.step();
      ASSERT_EQ(sim.state().position, Eigen::Vector3d::Zero()) << i;
      ASSERT_EQ(sim.state().velocity, Eigen::Vector3d::Zero()) << i;
      ASSERT_EQ(sim.state().body_rates, Eigen::Vector3d::Zero()) << i;
    }
    EXPECT_TRUE(sim.resting());
  }
  State s;
  s.position = Eigen::Vector3d(1, -1, 0.3);
  s.velocity = Eigen::Vector3d(0.5, 0.0, -20.0);
  s.body_rates = Eigen::Vector3d(0.1, 0.2, 0.3);
  Simulator el(p, eulerLagrange()), ne(p, newtonEuler());
  ASSERT_TRUE(el.setState(s));
  ASSERT_TRUE(ne.setState(s));
  for (int i = 0; i < 2000; ++i)
  {
    el.step();
    ne.step();
    ASSERT_GE(el.state().position.z(), p.ground_height) << i;
    ASSERT_LT(difference(el.state(), ne.state()), 1e-9) << i;
  }
  EXPECT_TRUE(el.resting());
  EXPECT_EQ(el.state().velocity, Eigen::Vector3d::Zero());
}

TEST(EulerLagrangeSimulator, ANonFiniteStepKeepsTheLastFiniteState)
{
  // As with Newton-Euler: the Euler-Lagrange step overflows, its retry on Newton-Euler
  // too; the step is discarded and counted once, and not as a singular step.
  Parameters p;
  p.ground_enabled = false;
  Simulator sim(p, eulerLagrange());
  State s;
  s.position = Eigen::Vector3d(0, 0, 2);
  ASSERT_TRUE(sim.setState(s));
  Disturbance d;
  d.force_world.x() = 1e308;  // finite, but the acceleration overflows
  ASSERT_TRUE(sim.setDisturbance(d));
  sim.step();
  EXPECT_EQ(sim.numericalFailures(), 1u);
  EXPECT_EQ(sim.singularSteps(), 0u);
  EXPECT_TRUE(sim.state().isValid());
  EXPECT_EQ(sim.state().position, Eigen::Vector3d(0, 0, 2));
}

/// A flight from a random state with constant, asymmetric rotor speeds.
struct Flight
{
  Parameters params;
  State start;
  Eigen::Vector4d command;
};

State fly(const Flight& flight, const SimulatorOptions& options, double duration, double* max_abs_pitch = nullptr,
          std::uint64_t* singular_steps = nullptr)
{
  Simulator sim(flight.params, options);
  EXPECT_TRUE(sim.setState(flight.start));
  sim.setCommand(flight.command);
  const auto steps = static_cast<long>(std::llround(duration / options.time_step));
  for (long i = 0; i < steps; ++i)
  {
    sim.step();
    if (max_abs_pitch)
      *max_abs_pitch = std::max(*max_abs_pitch, std::abs(eulerFromQuaternion(sim.state().orientation).y()));
  }
  if (singular_steps)
    *singular_steps = sim.singularSteps();
  EXPECT_EQ(sim.numericalFailures(), 0u);
  return sim.state();
}

TEST(EulerLagrangeSimulator, TrajectoriesAgreeWithNewtonEulerToIntegrationAccuracy)
{
  // Both forms integrate the same motion with RK4; their difference is the difference of
  // two O(h^4) integration errors, so halving the step divides it by ~16.
  constexpr double kDuration = 2.0;
  constexpr double kPitchBound = 75.0 * M_PI / 180.0;  // the runs stay away from the singularity
  constexpr int kFlights = 12;
  std::mt19937 rng(kSeed + 112);
  std::uniform_real_distribution<double> small(-0.3, 0.3), trim(-0.006, 0.006);
  int accepted = 0, tried = 0;
  double worst_fine = 0.0, min_ratio = 1e9, max_ratio = 0.0;
  while (accepted < kFlights && tried < 10 * kFlights)
  {
    ++tried;
    Flight flight;
    flight.params.ground_enabled = false;
    if (accepted % 2 == 1)
      flight.params.motor_time_constant = 0.02;  // half the flights with motor lag (and I_M dw/dt)
    flight.start.position = test::randomVector(&rng, 5.0);
    flight.start.velocity = test::randomVector(&rng, 2.0);
    flight.start.orientation = quaternionFromEuler(Eigen::Vector3d(small(rng), small(rng), 3 * small(rng) * M_PI));
    flight.start.body_rates = test::randomVector(&rng, 1.0);
    const double hover = flight.params.hoverRotorSpeed();
    flight.start.rotor_speeds.setConstant(hover);
    flight.command = hover * Eigen::Vector4d(1 + trim(rng), 1 + trim(rng), 1 + trim(rng), 1 + trim(rng));
    double max_pitch = 0.0;
    const State reference = fly(flight, newtonEuler(1e-3), kDuration, &max_pitch);
    if (max_pitch > kPitchBound)
      continue;  // this flight comes too close to theta = 90 deg
    ++accepted;

    double previous = 0.0;
    for (double h : { 0.01, 0.005, 0.0025 })
    {
      std::uint64_t singular = 0;
      const State el = fly(flight, eulerLagrange(h), kDuration, nullptr, &singular);
      const State ne = fly(flight, newtonEuler(h), kDuration);
      EXPECT_EQ(singular, 0u);
      const double d = difference(el, ne);
      EXPECT_LT(d, 1e-5) << h;
      if (previous > 0.0)
      {
        const double ratio = previous / d;
        EXPECT_GT(ratio, 12.0) << "h " << h << " flight " << accepted;
        EXPECT_LT(ratio, 20.0) << "h " << h << " flight " << accepted;
        min_ratio = std::min(min_ratio, ratio);
        max_ratio = std::max(max_ratio, ratio);
      }
      previous = d;
    }
    const double fine = difference(fly(flight, eulerLagrange(1e-3), kDuration), reference);
    EXPECT_LT(fine, 1e-8);
    worst_fine = std::max(worst_fine, fine);
  }
  EXPECT_EQ(accepted, kFlights);
  std::printf(
      "[ measured ] %d flights of %.0f s: EL - NE difference shrinks %.1f to %.1f times per halving of h; "
      "worst difference at h = 1 ms %.2e\n",
      accepted, kDuration, min_ratio, max_ratio, worst_fine);
}

/// A motion through theta = +-90 deg: `flip` = a powered flip (a pitch torque from
/// rotors 1 and 3, with gravity and thrust), otherwise a free tumble about the body y
/// axis at `rate`. The roll of 0.01 rad makes the body x axis pass 0.57 deg from the
/// vertical, so |theta| comes within 0.6 deg of 90 deg (inside the Newton-Euler zone)
/// without hitting the gimbal lock exactly.
struct Crossing
{
  Parameters params;
  State start;
  Eigen::Vector4d command = Eigen::Vector4d::Zero();
};

Crossing crossing(bool flip, double rate)
{
  Crossing c;
  c.start.orientation = quaternionFromEuler(Eigen::Vector3d(0.01, 0.0, -0.4));
  if (flip)
  {
    c.params.ground_enabled = false;
    const double hover = c.params.hoverRotorSpeed();
    c.command = hover * Eigen::Vector4d(0.98, 1.0, 1.02, 1.0);  // tau_theta > 0, omega_Gamma = 0
    c.start.rotor_speeds = c.command;
    c.start.position.z() = 10.0;
  }
  else
  {
    c.params = test::freeBody();
    c.start.body_rates = Eigen::Vector3d(0.0, rate, 0.0);
  }
  return c;
}

TEST(EulerLagrangeSimulator, CrossesNinetyDegreesOfPitchOnNewtonEuler)
{
  // The Euler-Lagrange steps hand over to Newton-Euler near the singularity, the state
  // stays finite, and the motion is the Newton-Euler one, step by step.
  for (double dt : { 1e-3, 1e-2 })
  {
    for (const auto& [flip, rate] : { std::pair<bool, double>(false, 4.0), { false, -4.0 }, { true, 0.0 } })
    {
      const Crossing c = crossing(flip, rate);
      Simulator el(c.params, eulerLagrange(dt)), ne(c.params, newtonEuler(dt));
      ASSERT_TRUE(el.setState(c.start));
      ASSERT_TRUE(ne.setState(c.start));
      el.setCommand(c.command);
      ne.setCommand(c.command);
      double worst = 0.0, max_pitch = 0.0;
      const auto steps = static_cast<long>(std::llround(2.0 / dt));
      for (long i = 0; i < steps; ++i)
      {
        el.step();
        ne.step();
        ASSERT_TRUE(el.state().isValid()) << i;
        worst = std::max(worst, difference(el.state(), ne.state()));
        max_pitch = std::max(max_pitch, std::abs(eulerFromQuaternion(el.state().orientation).y()));
      }
      EXPECT_GT(max_pitch, std::acos(Simulator::kEulerLagrangeMinCosPitch));  // it went through
      EXPECT_GT(el.singularSteps(), 0u);
      EXPECT_EQ(ne.singularSteps(), 0u);
      EXPECT_EQ(el.numericalFailures(), 0u);
      EXPECT_LT(worst, dt < 5e-3 ? 1e-6 : 5e-6) << dt << " " << flip << " " << rate;
      std::printf(
          "[ measured ] through theta = 90 deg (%s), h = %g s: max |theta| %.2f deg, %llu singular steps, "
          "worst EL - NE difference %.2e\n",
          flip ? "powered flip" : (rate > 0 ? "tumble +4 rad/s" : "tumble -4 rad/s"), dt, max_pitch * 180 / M_PI,
          static_cast<unsigned long long>(el.singularSteps()), worst);
    }
  }
}

TEST(EulerLagrangeSimulator, TorqueFreeTumblingConservesEnergyAndMomentum)
{
  // Through every attitude, singular ones included.
  Parameters p = test::freeBody();
  p.inertia = Eigen::Vector3d(3e-3, 5e-3, 7e-3);
  Simulator sim(p, eulerLagrange());
  std::mt19937 rng(kSeed + 113);
  State s;
  s.orientation = test::randomQuaternion(&rng);
  s.body_rates = test::randomVector(&rng, 6.0);
  ASSERT_TRUE(sim.setState(s));
  const auto energy = [&p](const State& x) { return 0.5 * x.body_rates.dot(p.inertia.cwiseProduct(x.body_rates)); };
  const auto momentum = [&p](const State& x)
  { return Eigen::Vector3d(x.orientation * p.inertia.cwiseProduct(x.body_rates)); };
  const double e0 = energy(sim.state());
  const Eigen::Vector3d L0 = momentum(sim.state());
  double worst_e = 0.0, worst_l = 0.0;
  for (int k = 0; k < 10; ++k)
  {
    run(&sim, 1.0);
    worst_e = std::max(worst_e, std::abs(energy(sim.state()) - e0) / e0);
    worst_l = std::max(worst_l, (momentum(sim.state()) - L0).norm() / L0.norm());
  }
  EXPECT_LT(worst_e, 1e-7);
  EXPECT_LT(worst_l, 1e-7);
  std::printf(
      "[ measured ] 10 s torque-free tumble: relative energy drift %.2e, momentum drift %.2e, "
      "%llu singular steps\n",
      worst_e, worst_l, static_cast<unsigned long long>(sim.singularSteps()));
}

}  // namespace
}  // namespace quadcopter_sim
