//! georay-render tests: one binary, one shared device (lavapipe in CI; no adapter is a failure).

mod suite;
