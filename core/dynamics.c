/* The double integrator (core/dynamics.h). */
#include "core/dynamics.h"

#include <math.h>

arm_dyn_coeffs_t arm_dyn_coeffs(double dt_s) {
    arm_dyn_coeffs_t c = { dt_s, dt_s * dt_s / 2, dt_s };
    return c;
}

void arm_dyn_step(const double x[ARM_DYN_NX], const double u[ARM_DYN_NU], double dt_s,
                  double out[ARM_DYN_NX]) {
    for (int a = 0; a < ARM_DYN_AXES; a++) {
        const double r = x[ARM_DYN_POS(a)], v = x[ARM_DYN_VEL(a)];
        out[ARM_DYN_POS(a)] = arm_dyn_axis_pos(r, v, u[a], dt_s);
        out[ARM_DYN_VEL(a)] = arm_dyn_axis_vel(v, u[a], dt_s);
    }
}

void arm_dyn_reach_axis(double r0_m, double v0_mps, double T_s, double a_max_mps2, double v_max_mps,
                        int n, double *lo, double *hi, double *vlo, double *vhi) {
    lo[0] = hi[0] = r0_m;
    vlo[0] = vhi[0] = v0_mps;
    for (int l = 0; l < n; l++) {
        double vh = fmin(v_max_mps, vhi[l] + T_s * a_max_mps2);
        double vl = fmax(-v_max_mps, vlo[l] - T_s * a_max_mps2);
        hi[l + 1] = hi[l] + T_s * (vhi[l] + vh) / 2.0;
        lo[l + 1] = lo[l] + T_s * (vlo[l] + vl) / 2.0;
        vhi[l + 1] = vh;
        vlo[l + 1] = vl;
    }
}
