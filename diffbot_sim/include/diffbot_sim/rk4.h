#pragma once

namespace diffbot_sim
{

/**
 * \brief One classical fourth-order Runge-Kutta step of x' = f(x) (autonomous; inputs held over the step).
 * \param f derivative function, f(x) -> x'
 * \param x state at the start of the step
 * \param dt step length [s]
 * \return state at the end of the step
 */
template <typename Vector, typename Derivative>
Vector rk4Step(const Derivative& f, const Vector& x, double dt)
{
  const Vector k1 = f(x);
  const Vector k2 = f(Vector(x + (0.5 * dt) * k1));
  const Vector k3 = f(Vector(x + (0.5 * dt) * k2));
  const Vector k4 = f(Vector(x + dt * k3));
  return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

}  // namespace diffbot_sim
