// The computational frame relative to the lab frame, for output: the flow may
// be solved in the frame translating with the eye wall (-wall_treatment
// boundary, body/wall.hpp), x' = x - dx, u' = u - du e_x, with dx = X_p(t)
// and du = U_w(t); everything written is taken back to the lab frame,
//     x = x' + dx,   u = u' + du   (v, p and the vorticity are unchanged).
// Zero without a wall or with the immersed wall (the lab frame itself).
#pragma once

namespace rf {

struct FrameShift {
  double dx = 0;  // X_p(t): lab x of the computational origin
  double du = 0;  // U_w(t): lab x velocity of the computational frame
};

}  // namespace rf
