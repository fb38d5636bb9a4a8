// Euler angles of eq. (3) and the rate transformations of eqs. (4) and (12).
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "quadcopter_sim/rotation.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
using test::kRoundOff;
using test::kSeed;

/// Central differences of smooth trigonometric expressions with this step are
/// accurate to about step^2 ~ 1e-10 relative.
constexpr double kDiffStep = 1e-5;
constexpr double kDiffTolerance = 1e-7;

/// eq. (3), written out entry by entry as the paper prints it.
Eigen::Matrix3d printedRotation(double phi, double theta, double psi)
{
  const double cf = std::cos(phi), sf = std::sin(phi), ct = std::cos(theta), st = std::sin(theta);
  const double cp = std::cos(psi), sp = std::sin(psi);
  Eigen::Matrix3d R;
  R << cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf,  //
      sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf,   //
      -st, ct * sf, ct * cf;
  return R;
}

Eigen::Vector3d randomAngles(std::mt19937* rng, double max_pitch)
{
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), pitch(-max_pitch, max_pitch);
  return Eigen::Vector3d(angle(*rng), pitch(*rng), angle(*rng));
}

/// The skew-symmetric part of R^T dR/dt as a vector: the body rates.
Eigen::Vector3d vee(const Eigen::Matrix3d& S)
{
  return Eigen::Vector3d(S(2, 1), S(0, 2), S(1, 0));
}

TEST(Rotation, QuaternionMatchesEquation3)
{
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 1000; ++i)
  {
    const Eigen::Vector3d rpy = randomAngles(&rng, M_PI / 2);
    const Eigen::Matrix3d R = quaternionFromEuler(rpy).toRotationMatrix();
    EXPECT_LT((R - printedRotation(rpy.x(), rpy.y(), rpy.z())).cwiseAbs().maxCoeff(), kRoundOff);
  }
}

TEST(Rotation, EulerAnglesRoundTrip)
{
  std::mt19937 rng(kSeed + 1);
  for (int i = 0; i < 1000; ++i)
  {
    const Eigen::Vector3d rpy = randomAngles(&rng, 1.55);
    const Eigen::Vector3d back = eulerFromQuaternion(quaternionFromEuler(rpy));
    EXPECT_LT((back - rpy).cwiseAbs().maxCoeff(), 1e-9) << rpy.transpose() << " -> " << back.transpose();
  }
}

TEST(Rotation, GimbalLockGivesTheSameRotation)
{
  for (double theta : { M_PI / 2, -M_PI / 2 })
  {
    const Eigen::Quaterniond q = quaternionFromEuler(Eigen::Vector3d(0.3, theta, -1.1));
    const Eigen::Vector3d rpy = eulerFromQuaternion(q);
    ASSERT_TRUE(rpy.allFinite());
    EXPECT_NEAR(rpy.y(), theta, 1e-6);
    EXPECT_EQ(rpy.x(), 0.0);
    EXPECT_LT(quaternionFromEuler(rpy).angularDistance(q), 1e-6);
  }
}

TEST(Rotation, WetaMapsEulerRatesToBodyRates)
{
  // nu = vee(R^T dR/dt) along eta(t) = eta0 + eta_dot t must equal W_eta eta_dot (eq. 4).
  std::mt19937 rng(kSeed + 2);
  for (int i = 0; i < 200; ++i)
  {
    const Eigen::Vector3d eta = randomAngles(&rng, 1.4);
    const Eigen::Vector3d eta_dot = test::randomVector(&rng, 3.0);
    const Eigen::Matrix3d R = quaternionFromEuler(eta).toRotationMatrix();
    const Eigen::Matrix3d dR = (quaternionFromEuler(eta + kDiffStep * eta_dot).toRotationMatrix() -
                                quaternionFromEuler(eta - kDiffStep * eta_dot).toRotationMatrix()) /
                               (2 * kDiffStep);
    const Eigen::Vector3d nu = vee(R.transpose() * dR);
    EXPECT_LT((eulerRateToBodyRate(eta) * eta_dot - nu).norm(), kDiffTolerance * (1 + nu.norm()));
    EXPECT_LT((eulerRates(eta, nu) - eta_dot).norm(), kDiffTolerance * (1 + eta_dot.norm()) * 10);
  }
}

TEST(Rotation, WetaInverseIsTheInverse)
{
  std::mt19937 rng(kSeed + 3);
  for (int i = 0; i < 1000; ++i)
  {
    const Eigen::Vector3d eta = randomAngles(&rng, 1.5);
    const Eigen::Matrix3d product = eulerRateToBodyRate(eta) * bodyRateToEulerRate(eta);
    EXPECT_LT((product - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-10);
  }
}

TEST(Rotation, Equation12DerivativeMatchesFiniteDifferences)
{
  std::mt19937 rng(kSeed + 4);
  for (int i = 0; i < 200; ++i)
  {
    const Eigen::Vector3d eta = randomAngles(&rng, 1.3);
    const Eigen::Vector3d eta_dot = test::randomVector(&rng, 2.0);
    const Eigen::Matrix3d numeric =
        (bodyRateToEulerRate(eta + kDiffStep * eta_dot) - bodyRateToEulerRate(eta - kDiffStep * eta_dot)) /
        (2 * kDiffStep);
    const Eigen::Matrix3d analytic = bodyRateToEulerRateDerivative(eta, eta_dot);
    EXPECT_LT((numeric - analytic).cwiseAbs().maxCoeff(), 1e-6 * (1 + numeric.cwiseAbs().maxCoeff()));
  }
}

TEST(Rotation, EulerAccelerationsDifferentiateEulerRates)
{
  // eta_ddot of eq. (12) equals d/dt (W_eta^-1(eta(t)) nu(t)) with nu(t) = nu0 + nu_dot t.
  std::mt19937 rng(kSeed + 5);
  for (int i = 0; i < 200; ++i)
  {
    const Eigen::Vector3d eta = randomAngles(&rng, 1.3);
    const Eigen::Vector3d nu = test::randomVector(&rng, 2.0);
    const Eigen::Vector3d nu_dot = test::randomVector(&rng, 5.0);
    const Eigen::Vector3d eta_dot = eulerRates(eta, nu);
    const Eigen::Vector3d numeric = (eulerRates(eta + kDiffStep * eta_dot, nu + kDiffStep * nu_dot) -
                                     eulerRates(eta - kDiffStep * eta_dot, nu - kDiffStep * nu_dot)) /
                                    (2 * kDiffStep);
    EXPECT_LT((eulerAccelerations(eta, nu, nu_dot) - numeric).norm(), 1e-5 * (1 + numeric.norm()));
  }
}

}  // namespace
}  // namespace quadcopter_sim
