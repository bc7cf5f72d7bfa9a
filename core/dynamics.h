/*
 * The robot dynamics, written once: a planar double integrator per robot
 * (docs/PLANNER_MODEL.md "Robot model"), used by the sim's integration (sim/world.c), the
 * planner's rollouts and braking trajectories (planner/planner.c), the plan checker
 * (planner/checker.c), the firmware's reference (firmware/controller.c) and the MILP's
 * reachability bounds (planner/milp.c through arm_geom_reach_axis).
 *
 * State x = [rx vx ry vy] (m, m/s), input u = [ax ay] (m/s^2), constant over an interval of
 * length dt (s). The exact discretisation of r'' = u over dt is, per axis,
 *     r(dt) = r + v dt + u dt^2 / 2,      v(dt) = v + u dt,
 * i.e. x+ = A(dt) x + B(dt) u with A = [1 dt; 0 1], B = [dt^2/2; dt] on each axis. The same
 * formula evaluates a sampled trajectory between its samples (tau in [0, T]).
 *
 * Floating point: every function evaluates r + v*dt + ((0.5*u)*dt)*dt and v + u*dt in this
 * order, so two callers that integrate the same values get the same bits (the sim and the
 * host or target firmware do). The MILP's equality rows use the coefficients of
 * arm_dyn_coeffs (dt and dt*dt/2); for dt = 1 s (every shipped scenario) both forms are
 * exact to the same bits.
 *
 * Pure functions: no allocation, no globals, no libm beyond fmin/fmax (reach); in-place
 * use (out == x) is allowed. Units: metres, seconds.
 */
#ifndef ARM_DYNAMICS_H
#define ARM_DYNAMICS_H

#define ARM_DYN_NX   4 /* state: rx, vx, ry, vy */
#define ARM_DYN_NU   2 /* input: ax, ay */
#define ARM_DYN_AXES 2

/* Index of axis a's position and velocity in the state (a = 0 for x, 1 for y). */
#define ARM_DYN_POS(a) (2 * (a))
#define ARM_DYN_VEL(a) (2 * (a) + 1)

/* Coefficients of the discretised system over dt for one axis:
 *     r+ = r + pos_per_vel v + pos_per_input u,   v+ = v + vel_per_input u. */
typedef struct arm_dyn_coeffs {
    double pos_per_vel_s;    /* dt */
    double pos_per_input_s2; /* dt^2 / 2 */
    double vel_per_input_s;  /* dt */
} arm_dyn_coeffs_t;

/* The coefficients above for interval dt_s. */
arm_dyn_coeffs_t arm_dyn_coeffs(double dt_s);

/* One axis: (r, v) after dt_s under constant input u_mps2. */
static inline double arm_dyn_axis_pos(double r_m, double v_mps, double u_mps2, double dt_s) {
    return r_m + v_mps * dt_s + 0.5 * u_mps2 * dt_s * dt_s;
}
static inline double arm_dyn_axis_vel(double v_mps, double u_mps2, double dt_s) {
    return v_mps + u_mps2 * dt_s;
}

/* State after dt_s from x under constant input u (exact). out may alias x. */
void arm_dyn_step(const double x[ARM_DYN_NX], const double u[ARM_DYN_NU], double dt_s,
                  double out[ARM_DYN_NX]);

/* Reachability of one axis under |u| <= a_max and |v(l)| <= v_max for l >= 1, from
 * (r0, v0) over n steps of T: lo[l], hi[l] (l = 0..n) bound the position r(l) (exact for
 * the per-axis relaxation: greedy full acceleration with the speed cap), vlo/vhi the
 * velocity. No clamping to the arena. Arrays hold n + 1 values. */
void arm_dyn_reach_axis(double r0_m, double v0_mps, double T_s, double a_max_mps2, double v_max_mps,
                        int n, double *lo, double *hi, double *vlo, double *vhi);

#endif /* ARM_DYNAMICS_H */
