//! Bounding volume hierarchy over triangles.
