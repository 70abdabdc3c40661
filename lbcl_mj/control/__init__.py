"""The controller's side of the loop: the observer of Δ (eqs. r_obs_update, acc_obs_update;
E1), the tracking errors and the control law (eqs. error, resError, u), and the reference
x_d(t)."""
