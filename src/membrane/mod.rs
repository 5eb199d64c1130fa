//! The body's membrane (§2.1 of the seed paper): mesh, elastic energies and measurements.
