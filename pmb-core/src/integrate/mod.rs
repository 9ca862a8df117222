//! Adaptive Runge-Kutta with dense output and events (being written).
