#pragma once
// The CubbyFabricParams fields a program may change by name (loom-paper's and
// loom-panda's `--set NAME=VALUE`), to try a retuning of the fabric without
// rebuilding it. A constexpr table of names and accessors: no allocation, so
// usable anywhere, though only the host programs use it.
#include <cstring>

#include "loom/robots/panda/cubby_fabric.hpp"

namespace loom::panda {

struct CubbyFabricParamField {
  const char* name;
  Scalar& (*field)(CubbyFabricParams&);
};

inline constexpr CubbyFabricParamField cubby_fabric_param_fields[] = {
    {"desired_speed_m_s", [](CubbyFabricParams& p) -> Scalar& { return p.desired_speed_m_s; }},
    {"gain_reference_speed_m_s", [](CubbyFabricParams& p) -> Scalar& { return p.gain_reference_speed_m_s; }},
    {"boost_gain_scale", [](CubbyFabricParams& p) -> Scalar& { return p.boost_gain_scale; }},
    {"joint_execution_weight", [](CubbyFabricParams& p) -> Scalar& { return p.joint_execution_weight; }},
    {"default_config.lambda_dc", [](CubbyFabricParams& p) -> Scalar& { return p.default_config.lambda_dc; }},
    {"default_config.k", [](CubbyFabricParams& p) -> Scalar& { return p.default_config.k; }},
    {"default_config.path_damping",
     [](CubbyFabricParams& p) -> Scalar& { return p.default_config.path_damping; }},
    {"default_config.alpha_psi", [](CubbyFabricParams& p) -> Scalar& { return p.default_config.alpha_psi; }},
    {"joint_limit.lambda", [](CubbyFabricParams& p) -> Scalar& { return p.joint_limit.lambda; }},
    {"joint_limit.alpha_1", [](CubbyFabricParams& p) -> Scalar& { return p.joint_limit.alpha_1; }},
    {"joint_limit.alpha_2", [](CubbyFabricParams& p) -> Scalar& { return p.joint_limit.alpha_2; }},
    {"joint_limit.alpha_3", [](CubbyFabricParams& p) -> Scalar& { return p.joint_limit.alpha_3; }},
    {"joint_limit.alpha_4", [](CubbyFabricParams& p) -> Scalar& { return p.joint_limit.alpha_4; }},
    {"objective.k", [](CubbyFabricParams& p) -> Scalar& { return p.objective.k; }},
    {"objective.m_low", [](CubbyFabricParams& p) -> Scalar& { return p.objective.m_low; }},
    {"objective.m_high", [](CubbyFabricParams& p) -> Scalar& { return p.objective.m_high; }},
    {"objective.alpha_m", [](CubbyFabricParams& p) -> Scalar& { return p.objective.alpha_m; }},
    {"objective.radius", [](CubbyFabricParams& p) -> Scalar& { return p.objective.radius; }},
    {"objective.alpha_psi", [](CubbyFabricParams& p) -> Scalar& { return p.objective.alpha_psi; }},
    {"straight_line.mass", [](CubbyFabricParams& p) -> Scalar& { return p.straight_line.mass; }},
    {"straight_line.k", [](CubbyFabricParams& p) -> Scalar& { return p.straight_line.k; }},
    {"speed.damping_low", [](CubbyFabricParams& p) -> Scalar& { return p.speed.damping_low; }},
    {"speed.damping_high", [](CubbyFabricParams& p) -> Scalar& { return p.speed.damping_high; }},
    {"speed.radius_r", [](CubbyFabricParams& p) -> Scalar& { return p.speed.radius_r; }},
    {"speed.alpha_beta", [](CubbyFabricParams& p) -> Scalar& { return p.speed.alpha_beta; }},
    {"speed.alpha_eta", [](CubbyFabricParams& p) -> Scalar& { return p.speed.alpha_eta; }},
    {"speed.alpha_shift", [](CubbyFabricParams& p) -> Scalar& { return p.speed.alpha_shift; }},
    {"extraction.m_high", [](CubbyFabricParams& p) -> Scalar& { return p.extraction.m_high; }},
    {"extraction.alpha_2", [](CubbyFabricParams& p) -> Scalar& { return p.extraction.alpha_2; }},
    {"extraction_joint_length_m",
     [](CubbyFabricParams& p) -> Scalar& { return p.extraction_joint_length_m; }},
    {"collision.k_b", [](CubbyFabricParams& p) -> Scalar& { return p.collision.k_b; }},
    {"collision.alpha_b", [](CubbyFabricParams& p) -> Scalar& { return p.collision.alpha_b; }},
    {"waypoint.mass", [](CubbyFabricParams& p) -> Scalar& { return p.waypoint.mass; }},
    {"waypoint.k", [](CubbyFabricParams& p) -> Scalar& { return p.waypoint.k; }},
    {"default_config_min_clearance_m",
     [](CubbyFabricParams& p) -> Scalar& { return p.default_config_min_clearance_m; }},
};

/// The field called `name`, or nullptr if there is none.
inline Scalar* cubby_fabric_param(CubbyFabricParams& params, const char* name) {
  for (const CubbyFabricParamField& f : cubby_fabric_param_fields)
    if (std::strcmp(name, f.name) == 0) return &f.field(params);
  return nullptr;
}

}  // namespace loom::panda
