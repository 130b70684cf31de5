#include "engine/model/parameters.h"

namespace shc::model {

Resolutions PrintedEquations() {
  Resolutions r;
  r.r1_dihedral_away_from_wind = false;
  r.r2_fuselage_downwash = false;
  r.r3_stabilizer_restoring = false;
  r.r4_sign_of_forward_speed = false;
  r.r5_rotor_speed_minus_yaw_rate = false;
  r.r7_tail_advance_sqrt = false;
  r.r9_wake_height_from_disk = false;
  return r;
}

}  // namespace shc::model
