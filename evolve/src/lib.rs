//! sos-evolve
