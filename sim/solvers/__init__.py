"""What is solved on a residual: windmill trim, linearisation over a revolution, Floquet stability of a point and
the names of its modes, the time integrators (generalised-alpha, explicit Runge-Kutta) behind one stepper contract,
the once-per-revolution map for controller design."""
