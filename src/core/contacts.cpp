#include "quadcopter_sim/contacts.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <nanoflann.hpp>

namespace quadcopter_sim
{
bool parseContactResponse(const std::string& name, ContactResponse* response)
{
  if (name == "none")
    *response = ContactResponse::kNone;
  else if (name == "crash")
    *response = ContactResponse::kCrash;
  else if (name == "push")
    *response = ContactResponse::kPush;
  else
    return false;
  return true;
}

const char* toString(ContactResponse response)
{
  switch (response)
  {
    case ContactResponse::kNone:
      return "none";
    case ContactResponse::kCrash:
      return "crash";
    case ContactResponse::kPush:
      return "push";
  }
  return "unknown";
}

namespace
{
/// Cell coordinates beyond this are clamped: far beyond any flight, and the
/// product with the hash primes cannot overflow meaningfully (unsigned wraps).
constexpr double kMaxCell = 4503599627370496.0;  // 2^52

std::int64_t cellCoordinate(double x, double cell)
{
  const double c = std::floor(x / cell);
  return static_cast<std::int64_t>(std::max(-kMaxCell, std::min(kMaxCell, c)));
}

/// The bucket of cell (x, y, z) in a table of mask + 1 buckets (a power of two): the
/// coordinates mixed by large odd multipliers and a 64-bit finaliser (as splitmix64),
/// so neighbouring cells of a regular formation spread over the table.
std::uint32_t bucketOf(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t mask)
{
  std::uint64_t h = static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL ^
                    static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL ^
                    static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ULL;
  h ^= h >> 32;
  h *= 0xD6E8FEB86659FD93ULL;
  h ^= h >> 32;
  return static_cast<std::uint32_t>(h & mask);
}

bool finite(const Eigen::Vector3d& p)
{
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}
}  // namespace

ContactFinder::ContactFinder(double radius) : radius_(radius), cell_(2.0 * radius)
{
  if (!(radius > 0.0) || !std::isfinite(radius) || !std::isfinite(cell_))
    throw std::invalid_argument("contact radius must be a finite number > 0 [m], got " + std::to_string(radius));
}

void ContactFinder::find(const std::vector<Eigen::Vector3d>& positions, std::vector<ContactPair>* pairs)
{
  pairs->clear();
  const std::size_t n = positions.size();
  if (n < 2)
    return;
  if (n > 0xFFFFFFF0u)
    throw std::length_error("ContactFinder: too many vehicles");

  // A table of at least 2 N buckets keeps the expected bucket load below one half.
  std::size_t buckets = 16;
  while (buckets < 2 * n)
    buckets *= 2;
  const std::uint64_t mask = buckets - 1;

  cells_.resize(3 * n);
  finite_.resize(n);
  sorted_.resize(n);
  bucket_start_.assign(buckets + 1, 0);
  visited_.assign(buckets, 0);

  // Counting sort of the vehicles by bucket; stable, so each bucket lists its
  // vehicles in ascending index order.
  std::vector<std::uint32_t>& start = bucket_start_;
  for (std::size_t i = 0; i < n; ++i)
  {
    finite_[i] = finite(positions[i]) ? 1 : 0;
    if (!finite_[i])
      continue;
    std::int64_t* c = &cells_[3 * i];
    for (int axis = 0; axis < 3; ++axis)
      c[axis] = cellCoordinate(positions[i][axis], cell_);
    ++start[bucketOf(c[0], c[1], c[2], mask) + 1];
  }
  for (std::size_t b = 0; b < buckets; ++b)
    start[b + 1] += start[b];
  {
    std::vector<std::uint32_t>& fill = visited_;  // reused as the fill cursor, reset below
    for (std::size_t i = 0; i < n; ++i)
    {
      if (!finite_[i])
        continue;
      const std::int64_t* c = &cells_[3 * i];
      const std::uint32_t b = bucketOf(c[0], c[1], c[2], mask);
      sorted_[start[b] + fill[b]++] = static_cast<std::uint32_t>(i);
    }
    std::fill(fill.begin(), fill.end(), 0);
  }

  // Each vehicle scans the buckets of its 27 neighbouring cells (once each, even
  // when two cells share a bucket) for partners of higher index.
  const double contact2 = cell_ * cell_;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!finite_[i])
      continue;
    const std::size_t first_pair = pairs->size();
    const std::int64_t* c = &cells_[3 * i];
    const Eigen::Vector3d& p = positions[i];
    const std::uint32_t stamp = static_cast<std::uint32_t>(i) + 1;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz)
        {
          const std::uint32_t b = bucketOf(c[0] + dx, c[1] + dy, c[2] + dz, mask);
          if (visited_[b] == stamp)
            continue;
          visited_[b] = stamp;
          for (std::uint32_t k = start[b]; k < start[b + 1]; ++k)
          {
            const std::uint32_t j = sorted_[k];
            if (j <= i)
              continue;
            if ((positions[j] - p).squaredNorm() < contact2)
              pairs->push_back({ static_cast<std::uint32_t>(i), j });
          }
        }
    // The partners of i come bucket by bucket; sort them so the result does not
    // depend on the hash.
    std::sort(pairs->begin() + static_cast<std::ptrdiff_t>(first_pair), pairs->end());
  }
}

// ---------------------------------------------------------------------------
// The k-d tree.

struct KdTreeContactFinder::Index
{
  /// nanoflann's view of the finite positions.
  struct Cloud
  {
    const std::vector<Eigen::Vector3d>* points = nullptr;
    const std::vector<std::uint32_t>* finite = nullptr;  ///< indices of the finite positions
    std::size_t kdtree_get_point_count() const { return finite->size(); }
    double kdtree_get_pt(std::size_t k, std::size_t axis) const { return (*points)[(*finite)[k]][axis]; }
    template <class Box>
    bool kdtree_get_bbox(Box& /*box*/) const
    {
      return false;  // nanoflann computes it
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::size_t>;

  std::vector<std::uint32_t> finite;
  std::vector<std::pair<std::size_t, double>> matches;
};

KdTreeContactFinder::KdTreeContactFinder(double radius) : radius_(radius), index_(std::make_unique<Index>())
{
  if (!(radius > 0.0) || !std::isfinite(radius) || !std::isfinite(2.0 * radius))
    throw std::invalid_argument("contact radius must be a finite number > 0 [m], got " + std::to_string(radius));
}

KdTreeContactFinder::~KdTreeContactFinder() = default;
KdTreeContactFinder::KdTreeContactFinder(KdTreeContactFinder&&) noexcept = default;
KdTreeContactFinder& KdTreeContactFinder::operator=(KdTreeContactFinder&&) noexcept = default;

void KdTreeContactFinder::find(const std::vector<Eigen::Vector3d>& positions, std::vector<ContactPair>* pairs)
{
  pairs->clear();
  Index& index = *index_;
  index.finite.clear();
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (finite(positions[i]))
      index.finite.push_back(static_cast<std::uint32_t>(i));
  if (index.finite.size() < 2)
    return;
  Index::Cloud cloud;
  cloud.points = &positions;
  cloud.finite = &index.finite;
  // The positions move every step: the tree is rebuilt every time (N log N).
  Index::Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  const double contact2 = 4.0 * radius_ * radius_;  // nanoflann's L2_Simple radius is squared
  nanoflann::SearchParams params;
  params.sorted = false;
  for (std::uint32_t i : index.finite)
  {
    index.matches.clear();
    tree.radiusSearch(positions[i].data(), contact2, index.matches, params);
    const std::size_t first_pair = pairs->size();
    for (const auto& match : index.matches)
    {
      const std::uint32_t j = index.finite[match.first];
      if (j > i)
        pairs->push_back({ i, j });
    }
    std::sort(pairs->begin() + static_cast<std::ptrdiff_t>(first_pair), pairs->end());
  }
}

std::vector<ContactPair> findContactsBruteForce(const std::vector<Eigen::Vector3d>& positions, double radius)
{
  std::vector<ContactPair> pairs;
  const double contact2 = (2.0 * radius) * (2.0 * radius);
  for (std::size_t i = 0; i < positions.size(); ++i)
  {
    if (!finite(positions[i]))
      continue;
    for (std::size_t j = i + 1; j < positions.size(); ++j)
      if (finite(positions[j]) && (positions[j] - positions[i]).squaredNorm() < contact2)
        pairs.push_back({ static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j) });
  }
  return pairs;
}

bool elasticPush(double contact_distance, ContactBody* a, ContactBody* b)
{
  Eigen::Vector3d n = b->position - a->position;
  const double distance = n.norm();
  if (distance > 0.0)
    n /= distance;
  else
    n = Eigen::Vector3d::UnitX();
  const double total = a->mass + b->mass;

  // Remove the overlap, centre of mass fixed: a moves m_b / (m_a + m_b) of it.
  const double overlap = contact_distance - distance;
  if (overlap > 0.0)
  {
    a->position -= (overlap * b->mass / total) * n;
    b->position += (overlap * a->mass / total) * n;
  }

  const double approach = (a->velocity - b->velocity).dot(n);
  if (!(approach > 0.0))
    return false;  // separating (or moving side by side): no impulse
  // Elastic impulse along n, from conservation of momentum and of kinetic energy.
  const double impulse = 2.0 * a->mass * b->mass / total * approach;
  a->velocity -= (impulse / a->mass) * n;
  b->velocity += (impulse / b->mass) * n;
  return true;
}

}  // namespace quadcopter_sim
