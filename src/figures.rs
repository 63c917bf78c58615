//! Figures (PNG, SVG) for the paper's plots, drawn from the output tables.
