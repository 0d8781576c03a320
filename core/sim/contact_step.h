#pragma once
// The largest stable fixed step of the explicit RK4 while the vehicle stands on its feet.
//
// On the ground the contact's damping and the regularised friction add fast, heavily damped modes
// (for the Ingenuity template: roll/pitch damping 4 x 40 N s/m at 0.25 m on 0.03 kg m^2, friction
// slope mu m g / (4 v_reg) per foot on the yaw inertia) that a 20 ms step cannot follow: the
// explicit step is bounded by |R(h lambda)| <= 1, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, for every
// eigenvalue lambda of those modes. They are estimated here from the vehicle linearised as one
// rigid body (total mass, inertia about the centre of mass) resting on all its feet with the
// static load shared equally:
//     generalised coordinates (dp, dtheta) at the centre of mass, foot Jacobian J_f = [I, -[r_f x]]
//     K = sum_f J_f^T diag(0, 0, k) J_f            (normal springs, z down through the ground)
//     D = sum_f J_f^T diag(c_t, c_t, c) J_f        (normal dampers, friction slope at zero slip
//                                                   c_t = mu (m g / N_f) / v_reg, tanh'(0) = 1)
//     x' = [0 I; -M^-1 K  -M^-1 D] x,   M = diag(m, m, m, I_cm)
// and the step is the largest h for which every eigenvalue lies in RK4's stability region, times a
// safety factor for what the linearisation leaves out (rotors, hinged legs, a slope, loads that are
// not shared equally, slip). The simulator uses the smaller of this and the scenario's step while a
// foot is near the ground (docs/physics/simulator.md).
#include <complex>
#include <span>
#include <vector>

#include <Eigen/Core>

namespace rotorsweep::sim {

struct ContactStepInputs {
  double mass = 0;                                            // kg
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();          // kg m^2 about the CoM, body axes
  std::vector<Eigen::Vector3d> feet;                          // foot positions from the CoM, body axes (z down) [m]
  double stiffness = 0, damping = 0, friction = 0, slip_velocity = 0;  // per foot: N/m, N s/m, -, m/s
  double gravity = 0;                                         // m/s^2
  double safety = 0.9;                                        // factor on the bound
};

// Eigenvalues of the linearised standing vehicle (12, complex).
Eigen::VectorXcd ContactModeEigenvalues(const ContactStepInputs& in);

// Largest h with |R_RK4(h lambda)| <= 1 for all eigenvalues, times in.safety. +inf when there are
// no feet or no fast modes.
double StableRk4ContactStep(const ContactStepInputs& in);

// |R_RK4(z)| <= 1 (the RK4 stability region).
bool InRk4StabilityRegion(std::complex<double> z);

// The largest h with h * lambda inside the region along the ray (lambda != 0).
double Rk4StableStepAlong(std::complex<double> lambda);

// The rk4 step policy of the simulator, applied before every tick's advance (Simulator::Run).
// Near or on the ground the contact's fast modes bound the explicit step; in flight the free step
// holds. "Near" is a foot in contact, or the lowest foot closer to the terrain than a band that
// covers a tick of travel twice over (0.01 m + 2 |v| dt_tick), so a step never starts in the air
// and ends deep in the ground. The contact step is computed at the static load; the friction
// slope grows with the normal force, so a touchdown impact (10x the static load) shortens it in
// proportion: h = min(free_step, contact_step * min(1, reference_load / max_f F_f)).
struct Rk4StepPolicy {
  double free_step = 0;       // s: the step in flight (scenario step or the flying stability limit)
  double contact_step = 0;    // s: the bound near the ground at the reference load (+inf: none)
  double reference_load = 0;  // N per foot at which contact_step holds
};

struct Rk4StepInputs {
  double ground_speed = 0;       // m/s: horizontal speed of the B origin
  double vertical_velocity = 0;  // m/s: v_WB_W.z
  double dt_tick = 0;            // s
  int feet_in_contact = 0;       // at the last derivative evaluation
  double min_foot_height = 0;    // m: lowest foot above the terrain at the last tick
  std::span<const double> foot_force;  // N: normal force per foot at the last evaluation
};

// The step bound for the next tick.
double ChooseRk4Step(const Rk4StepPolicy& policy, const Rk4StepInputs& in);

}  // namespace rotorsweep::sim
