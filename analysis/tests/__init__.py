"""Tests of rods_analysis on synthetic data with known answers."""
