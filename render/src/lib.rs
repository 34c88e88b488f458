//! Off-screen wgpu renderer for georay (point clouds, image overlays); knows only plain matrices.
