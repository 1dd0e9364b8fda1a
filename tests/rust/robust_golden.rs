//! (filled by this session's work)
