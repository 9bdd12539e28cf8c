//! Line printer device (see issue 4).
