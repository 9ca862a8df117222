//! The gait pipeline: Table 1, hand-written references, closed-form checks.
