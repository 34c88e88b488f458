//! georay-render tests: one binary, one shared device (lavapipe in CI; no adapter is a failure).
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "tests and benches fail loudly on broken fixtures")]

mod suite;
