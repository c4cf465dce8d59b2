//! Camera paths, direct light, caustics, the film and image output.
