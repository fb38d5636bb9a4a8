// Vehicle-vehicle contacts of a swarm: each vehicle is a sphere of one common
// radius r about its centre of mass; two vehicles touch when their centres are
// closer than 2 r. Not part of the paper's model (which has one vehicle); the
// response is a choice of the user (ContactResponse).
//
// Two spatial indexes find the candidate pairs: a k-d tree (nanoflann, Debian
// libnanoflann-dev), rebuilt at every step, and a uniform grid hash (cells of edge 2 r,
// so a touching pair lies in the same or in adjacent cells). Measured against each
// other (benchmark/contact_benchmark.cpp, docs/benchmarks.md) they cost the same up to
// a few hundred vehicles, and from 1000 vehicles on the tree is 2-4 times cheaper (the
// grid's 27 random bucket lookups per vehicle leave the L1 cache), so the swarm uses
// KdTreeContactFinder. nanoflann is used in the implementation only: this header is
// Eigen and the standard library.
//
// ROS-free; deterministic: the pairs come out sorted by (first, second), whatever
// the order of the hash buckets.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace quadcopter_sim
{
/// Two vehicles in contact, by index; first < second.
struct ContactPair
{
  std::uint32_t first = 0;
  std::uint32_t second = 0;

  bool operator==(const ContactPair& other) const { return first == other.first && second == other.second; }
  bool operator<(const ContactPair& other) const
  {
    return first < other.first || (first == other.first && second < other.second);
  }
};

/// What the swarm does when two vehicles touch.
enum class ContactResponse
{
  kNone,   ///< count only; the vehicles pass through each other
  kCrash,  ///< both vehicles' rotors stop (commands refused until reset); they fall
  kPush    ///< an elastic push: velocities exchanged along the line of centres, overlap removed
};

/// Parses "none" / "crash" / "push"; returns false for anything else.
bool parseContactResponse(const std::string& name, ContactResponse* response);
const char* toString(ContactResponse response);

/// Finds the touching pairs among N spheres of radius r with a uniform grid hash (the
/// measured alternative to KdTreeContactFinder).
/// Holds its buffers, so find() allocates only when the swarm grows or when more
/// pairs touch than ever before.
class ContactFinder
{
 public:
  /// `radius`: r [m], > 0 and finite (throws std::invalid_argument otherwise).
  explicit ContactFinder(double radius);

  /// Every pair (i, j), i < j, with |p_i - p_j| < 2 r, sorted; into `pairs`
  /// (cleared first). Non-finite positions never touch anything.
  void find(const std::vector<Eigen::Vector3d>& positions, std::vector<ContactPair>* pairs);

  double radius() const { return radius_; }

 private:
  double radius_;
  double cell_;  ///< edge of a grid cell [m] = 2 r
  std::vector<std::int64_t> cells_;          ///< 3 cell coordinates per vehicle
  std::vector<std::uint32_t> bucket_start_;  ///< counting sort of the vehicles by bucket
  std::vector<std::uint32_t> sorted_;        ///< vehicle indices, bucket by bucket, ascending in each
  std::vector<std::uint32_t> visited_;       ///< per bucket: 1 + the last vehicle that scanned it
  std::vector<std::uint8_t> finite_;
};

/// The same search on a k-d tree (nanoflann), rebuilt at every call: the one the swarm uses.
class KdTreeContactFinder
{
 public:
  /// `radius`: r [m], > 0 and finite (throws std::invalid_argument otherwise).
  explicit KdTreeContactFinder(double radius);
  ~KdTreeContactFinder();
  KdTreeContactFinder(KdTreeContactFinder&&) noexcept;
  KdTreeContactFinder& operator=(KdTreeContactFinder&&) noexcept;

  /// Same contract as ContactFinder::find.
  void find(const std::vector<Eigen::Vector3d>& positions, std::vector<ContactPair>* pairs);

  double radius() const { return radius_; }

 private:
  struct Index;
  double radius_;
  std::unique_ptr<Index> index_;
};

/// Every touching pair by testing all N (N - 1) / 2 pairs: the reference the
/// indexes are tested against.
std::vector<ContactPair> findContactsBruteForce(const std::vector<Eigen::Vector3d>& positions, double radius);

/// One body of an elastic push: its mass [kg], position [m] and velocity [m/s] in
/// the world frame.
struct ContactBody
{
  double mass = 1.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

/// The elastic push of two touching spheres, in place. Along the line of centres
/// n = (p_b - p_a) / |p_b - p_a|, when the two approach (v_a - v_b) . n > 0, the
/// impulse J = 2 m_a m_b / (m_a + m_b) (v_a - v_b) . n is exchanged
/// (v_a -= J / m_a n, v_b += J / m_b n): momentum and kinetic energy are conserved
/// (equal masses swap their normal velocities). The overlap 2 r - |p_b - p_a| is
/// removed by moving both along n in inverse proportion to their masses, so the
/// centre of mass stays. Coincident centres use n = e_x. Returns true when the
/// velocities changed (the pair was approaching).
bool elasticPush(double contact_distance, ContactBody* a, ContactBody* b);

}  // namespace quadcopter_sim
