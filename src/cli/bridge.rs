//! `wetgran bridge` (in progress).
