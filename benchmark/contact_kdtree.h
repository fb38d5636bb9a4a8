// The k-d tree alternative to the core's grid hash (quadcopter_sim/contacts.h),
// on nanoflann (Debian libnanoflann-dev). Kept for the benchmark that chose the
// grid, and tested against the brute force like the grid; not part of the core,
// which stays Eigen and the standard library.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nanoflann.hpp>

#include "quadcopter_sim/contacts.h"

namespace quadcopter_sim
{
class KdTreeContactFinder
{
 public:
  explicit KdTreeContactFinder(double radius) : radius_(radius) {}

  /// Same contract as ContactFinder::find (positions must be finite here).
  void find(const std::vector<Eigen::Vector3d>& positions, std::vector<ContactPair>* pairs)
  {
    pairs->clear();
    if (positions.size() < 2)
      return;
    Cloud cloud { &positions };
    // The positions move every step, so the tree is rebuilt every time.
    Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree.buildIndex();
    const double contact2 = 4.0 * radius_ * radius_;
    nanoflann::SearchParams params;
    params.sorted = false;
    for (std::size_t i = 0; i < positions.size(); ++i)
    {
      matches_.clear();
      tree.radiusSearch(positions[i].data(), contact2, matches_, params);
      const std::size_t first_pair = pairs->size();
      for (const auto& match : matches_)
        if (match.first > i)
          pairs->push_back({ static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(match.first) });
      std::sort(pairs->begin() + static_cast<std::ptrdiff_t>(first_pair), pairs->end());
    }
  }

 private:
  struct Cloud
  {
    const std::vector<Eigen::Vector3d>* points;
    std::size_t kdtree_get_point_count() const { return points->size(); }
    double kdtree_get_pt(std::size_t index, std::size_t axis) const { return (*points)[index][axis]; }
    template <class Box>
    bool kdtree_get_bbox(Box& /*box*/) const
    {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, std::size_t>;

  double radius_;
  std::vector<std::pair<std::size_t, double>> matches_;
};

}  // namespace quadcopter_sim
