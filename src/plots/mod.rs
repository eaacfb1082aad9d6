//! Figures (PNG and SVG) of plans and tracked runs, drawn with plotters.
