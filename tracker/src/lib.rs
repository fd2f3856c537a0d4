//! # vts-tracker: the spatial-touch tracker
//!
//! Consumes [`vts_camera::DepthFrame`]s only; it never sees ground truth. The pipeline
//! (median filter, depth keying, segmentation, labelling, moments, association, filters,
//! touch planes, events) lands with its own issue; this crate holds its place in the
//! workspace so the dependency direction `tracker → camera` is fixed from the start.
#![deny(missing_docs)]

pub use vts_camera as camera;
