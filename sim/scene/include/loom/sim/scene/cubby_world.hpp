#pragma once
// The bridge from the fabric's cubby scene (robots/panda) to a simulator scene.
// Its own header: scene.hpp stays free of robots/panda.
#include "loom/robots/panda/cubby_scene.hpp"
#include "loom/sim/scene/scene.hpp"

namespace loom::sim::scene {

/// The simulator's copy of the fabric's cubby world (robots/panda
/// make_cubby_scene, in the frame of the robot base the scene was made for):
/// one box per wall. The table (the slab below z = 0) is left out: the base
/// links stand on it (Franka's link0/link1 capsules reach below the mounting
/// plane). sim/scenes/cubbies.scene is the same world as a file.
Scene scene_from_cubbies(const loom::panda::CubbyScene& cubbies);

}  // namespace loom::sim::scene
