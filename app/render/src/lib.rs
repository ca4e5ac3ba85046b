//! dynasim's renderer (work in progress).
