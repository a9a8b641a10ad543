#pragma once
// Building blocks of the hand-made scenes of the rule tests.

#include <cstdint>

#include "cf/scene/scene.hpp"

namespace cf::rules::test {

/// The ego's history at -1.5, -1.0, -0.5 and 0 s: driving along +x at constant speed v, reference point at the
/// origin at t0.
inline void constant_speed_history(cf::scene::Scene& s, double v) {
  for (const std::int64_t t : {-1500000, -1000000, -500000, 0}) {
    cf::scene::EgoState st;
    st.t_us = t;
    st.pose = Pose2{Eigen::Vector2d(v * static_cast<double>(t) * 1e-6, 0.0), 0.0};
    st.speed_mps = v;
    s.ego.history.push_back(st);
  }
}

}  // namespace cf::rules::test
