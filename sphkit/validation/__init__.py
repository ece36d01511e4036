"""Reduced observables and reference solutions used by validation tests and studies."""
