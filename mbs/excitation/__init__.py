"""Excitation: ground motion of any model (a moving base, its reactions and base loads) and
accelerograms (PEER AT2 and text records)."""
