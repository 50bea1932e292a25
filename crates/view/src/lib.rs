//! The cpfg view file (cpfg manual §8.1).
