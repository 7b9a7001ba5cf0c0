// The rotary servo reduced to a linear plant, for checks against a closed form.
#pragma once

#include "hil/rig/servo.hpp"

namespace hil::test {

// Viscous friction only, no amplifier limits in reach: ω' = (Kt·i − b·ω)/J is linear.
inline hil::rig::ServoOptions linear_servo_options() {
  hil::rig::ServoOptions o = hil::rig::default_rotary_servo();
  o.friction.coulomb_nm = 0.0;
  o.friction.viscous_nm_s_per_rad = 1e-4;
  o.amplifier.supply_v = 1e9;
  o.amplifier.current_limit_a = 1e3;
  o.controller.command_limit_v = 1e3;
  return o;
}

}  // namespace hil::test
