//! Stage 2: the specular path solver.
