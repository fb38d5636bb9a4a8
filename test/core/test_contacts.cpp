// Vehicle-vehicle contacts: the k-d tree and the grid hash find exactly the pairs
// of the brute force, in sorted order; the elastic
// push conserves momentum and kinetic energy.
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "quadcopter_sim/contacts.h"
#include "test_util.h"

namespace quadcopter_sim
{
namespace
{
/// Momentum and energy are sums of a few products of order one.
constexpr double kConservationTolerance = 1e-12;

std::vector<Eigen::Vector3d> randomPositions(std::mt19937* rng, std::size_t count, double extent)
{
  std::vector<Eigen::Vector3d> positions;
  for (std::size_t i = 0; i < count; ++i)
    positions.push_back(test::randomVector(rng, extent));
  return positions;
}

TEST(ContactFinder, FindsExactlyTheBruteForcePairsSorted)
{
  std::mt19937 rng(test::kSeed);
  ContactFinder grid(0.3);
  KdTreeContactFinder tree(0.3);
  std::vector<ContactPair> pairs;
  std::size_t total = 0;
  // From sparse to very dense: the dense ones put many vehicles in one cell.
  for (const double extent : { 50.0, 10.0, 3.0, 0.5 })
  {
    const auto positions = randomPositions(&rng, 400, extent);
    const auto expected = findContactsBruteForce(positions, 0.3);
    grid.find(positions, &pairs);
    EXPECT_EQ(pairs, expected) << "extent " << extent;
    tree.find(positions, &pairs);
    EXPECT_EQ(pairs, expected) << "extent " << extent;
    total += expected.size();
  }
  EXPECT_GT(total, 1000u);  // the comparison saw many contacts, not only empty lists
}

TEST(ContactFinder, NegativeCoordinatesAndCellBoundaries)
{
  // Pairs straddling the cell boundaries at 0 and at -2r on every axis.
  const double r = 0.5;
  std::vector<Eigen::Vector3d> positions;
  for (const double x : { -1.01, -0.99, -0.01, 0.01, 0.99, 1.01 })
    for (const double y : { -0.01, 0.01 })
      positions.emplace_back(x, y, -x);
  ContactFinder grid(r);
  std::vector<ContactPair> pairs;
  grid.find(positions, &pairs);
  EXPECT_EQ(pairs, findContactsBruteForce(positions, r));
  EXPECT_FALSE(pairs.empty());
}

TEST(ContactFinder, ContactIsStrictlyCloserThanTwoRadii)
{
  const double r = 0.25;
  ContactFinder grid(r);
  std::vector<ContactPair> pairs;
  grid.find({ Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2 * r, 0, 0) }, &pairs);
  EXPECT_TRUE(pairs.empty());
  grid.find({ Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(std::nextafter(2 * r, 0.0), 0, 0) }, &pairs);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].first, 0u);
  EXPECT_EQ(pairs[0].second, 1u);
}

TEST(ContactFinder, NonFiniteAndFarPositionsTouchNothingWrongly)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<Eigen::Vector3d> positions = {
    Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, 0, 0),       Eigen::Vector3d(inf, 0, 0),
    Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(1e300, 0, 0), Eigen::Vector3d(1e300, 0, 0),
  };
  ContactFinder grid(0.3);
  KdTreeContactFinder tree(0.3);
  std::vector<ContactPair> pairs;
  tree.find(positions, &pairs);
  EXPECT_EQ(pairs, findContactsBruteForce(positions, 0.3));
  grid.find(positions, &pairs);
  // (1, 3) near the origin, and the two vehicles at the same far point.
  EXPECT_EQ(pairs, findContactsBruteForce(positions, 0.3));
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], (ContactPair { 1, 3 }));
  EXPECT_EQ(pairs[1], (ContactPair { 4, 5 }));
}

TEST(ContactFinder, RejectsABadRadius)
{
  EXPECT_THROW(ContactFinder(0.0), std::invalid_argument);
  EXPECT_THROW(ContactFinder(-1.0), std::invalid_argument);
  EXPECT_THROW(ContactFinder(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(ContactFinder(std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(KdTreeContactFinder(0.0), std::invalid_argument);
  EXPECT_THROW(KdTreeContactFinder(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

TEST(ContactResponse, ParsesItsNames)
{
  for (const ContactResponse r : { ContactResponse::kNone, ContactResponse::kCrash, ContactResponse::kPush })
  {
    ContactResponse parsed = ContactResponse::kNone;
    ASSERT_TRUE(parseContactResponse(toString(r), &parsed));
    EXPECT_EQ(parsed, r);
  }
  ContactResponse parsed = ContactResponse::kPush;
  EXPECT_FALSE(parseContactResponse("bounce", &parsed));
  EXPECT_EQ(parsed, ContactResponse::kPush);
}

TEST(ElasticPush, ConservesMomentumAndEnergyForRandomPairs)
{
  std::mt19937 rng(test::kSeed);
  std::uniform_real_distribution<double> mass(0.2, 3.0);
  int pushed = 0;
  for (int trial = 0; trial < 200; ++trial)
  {
    ContactBody a { mass(rng), test::randomVector(&rng, 0.2), test::randomVector(&rng, 3.0) };
    ContactBody b { mass(rng), test::randomVector(&rng, 0.2), test::randomVector(&rng, 3.0) };
    const Eigen::Vector3d momentum = a.mass * a.velocity + b.mass * b.velocity;
    const double energy = 0.5 * a.mass * a.velocity.squaredNorm() + 0.5 * b.mass * b.velocity.squaredNorm();
    const Eigen::Vector3d centre = (a.mass * a.position + b.mass * b.position) / (a.mass + b.mass);
    const Eigen::Vector3d relative_before = a.velocity - b.velocity;
    const bool changed = elasticPush(1.0, &a, &b);
    pushed += changed ? 1 : 0;
    EXPECT_NEAR((a.mass * a.velocity + b.mass * b.velocity - momentum).norm(), 0.0, kConservationTolerance);
    EXPECT_NEAR(0.5 * a.mass * a.velocity.squaredNorm() + 0.5 * b.mass * b.velocity.squaredNorm(), energy,
                kConservationTolerance);
    EXPECT_NEAR(((a.mass * a.position + b.mass * b.position) / (a.mass + b.mass) - centre).norm(), 0.0,
                kConservationTolerance);
    // The overlap is gone, and afterwards the pair does not approach any more.
    EXPECT_NEAR((b.position - a.position).norm(), 1.0, kConservationTolerance);
    const Eigen::Vector3d n = (b.position - a.position).normalized();
    EXPECT_LE((a.velocity - b.velocity).dot(n), kConservationTolerance);
    if (!changed)
    {
      EXPECT_NEAR((a.velocity - b.velocity - relative_before).norm(), 0.0, kConservationTolerance);
    }
  }
  EXPECT_GT(pushed, 50);  // both branches were taken
  EXPECT_LT(pushed, 150);
}

TEST(ElasticPush, HeadOnOneDimensionalResults)
{
  // Equal masses exchange their velocities.
  ContactBody a { 0.5, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.0, 0.3, 0) };
  ContactBody b { 0.5, Eigen::Vector3d(0.4, 0, 0), Eigen::Vector3d(-2.0, 0, 0) };
  ASSERT_TRUE(elasticPush(0.5, &a, &b));
  EXPECT_NEAR(a.velocity.x(), -2.0, test::kRoundOff);
  EXPECT_NEAR(b.velocity.x(), 1.0, test::kRoundOff);
  EXPECT_NEAR(a.velocity.y(), 0.3, test::kRoundOff);  // the tangential part stays
  EXPECT_NEAR(a.position.x(), -0.05, test::kRoundOff);
  EXPECT_NEAR(b.position.x(), 0.45, test::kRoundOff);

  // m_a = 1 at u_a = 1 onto m_b = 3 at rest: v_a = (m_a - m_b) / (m_a + m_b) u_a = -0.5,
  // v_b = 2 m_a / (m_a + m_b) u_a = 0.5.
  ContactBody c { 1.0, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.0, 0, 0) };
  ContactBody d { 3.0, Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0, 0, 0) };
  c.velocity = Eigen::Vector3d(0, 0, 1.0);
  ASSERT_TRUE(elasticPush(0.5, &c, &d));
  EXPECT_NEAR(c.velocity.z(), -0.5, test::kRoundOff);
  EXPECT_NEAR(d.velocity.z(), 0.5, test::kRoundOff);
}

TEST(ElasticPush, CoincidentCentresSeparateAlongX)
{
  ContactBody a { 1.0, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero() };
  ContactBody b { 1.0, Eigen::Vector3d(1, 2, 3), Eigen::Vector3d::Zero() };
  EXPECT_FALSE(elasticPush(0.6, &a, &b));
  EXPECT_NEAR((b.position - a.position - Eigen::Vector3d(0.6, 0, 0)).norm(), 0.0, test::kRoundOff);
}

}  // namespace
}  // namespace quadcopter_sim
