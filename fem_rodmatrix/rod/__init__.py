"""The rod: Euler-Bernoulli beam (Hermite cubic) in dimensionless units, boundary conditions."""
