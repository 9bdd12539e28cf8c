//! Pen plotter device (see issue 5).
