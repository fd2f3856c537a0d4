//! Tile rows of a cast pass, and what each hit buffer remembers of the static hits.

use super::*;

/// Per tile of one hit buffer: whether it still holds exactly the static hits, so that
/// [`Caster::cast_all`] into the same buffer can skip copying them again. Keep one per
/// buffer, with that buffer only; it starts knowing nothing and forgets everything when the
/// caster's static instances change.
#[derive(Debug, Clone, Default)]
pub struct TileCache {
    pub(super) holds_static: Vec<bool>,
    pub(super) epoch: u64,
}

impl TileCache {
    pub(super) fn reset_unless(&mut self, epoch: u64, tiles: usize) {
        if self.epoch != epoch || self.holds_static.len() != tiles {
            self.holds_static.clear();
            self.holds_static.resize(tiles, false);
            self.epoch = epoch;
        }
    }
}

/// A whole [`Caster::tile_rows`] pass, to be split into its tile rows.
#[derive(Debug)]
pub struct TileRows<'a> {
    pub(super) caster: &'a Caster,
    pub(super) hits: &'a mut [Option<Hit>],
    pub(super) holds_static: &'a mut [bool],
}

impl<'a> TileRows<'a> {
    /// The tile rows, top to bottom, for casting on the current rayon pool.
    pub fn into_par_iter(self) -> impl IndexedParallelIterator<Item = TileRow<'a>> {
        let (caster, rays, tiles) = (self.caster, self.caster.tile_row_rays(), self.tiles_x());
        self.hits
            .par_chunks_mut(rays)
            .zip(self.holds_static.par_chunks_mut(tiles))
            .enumerate()
            .map(move |row| TileRow::new(caster, row))
    }

    /// The tile rows, top to bottom, for casting on the calling thread.
    pub fn into_serial_iter(self) -> impl Iterator<Item = TileRow<'a>> {
        let (caster, rays, tiles) = (self.caster, self.caster.tile_row_rays(), self.tiles_x());
        self.hits
            .chunks_mut(rays)
            .zip(self.holds_static.chunks_mut(tiles))
            .enumerate()
            .map(move |row| TileRow::new(caster, row))
    }

    pub(super) fn tiles_x(&self) -> usize {
        self.caster.grid.tiles_x as usize
    }
}

/// One tile row's share of a [`Caster::tile_rows`] pass.
#[derive(Debug)]
pub struct TileRow<'a> {
    pub(super) caster: &'a Caster,
    pub(super) ty: u32,
    pub(super) hits: &'a mut [Option<Hit>],
    pub(super) holds_static: &'a mut [bool],
}

impl<'a> TileRow<'a> {
    /// Tile row `ty` with its slices of the hits and of the cache, as the chunk iterators
    /// zip them.
    #[allow(clippy::type_complexity)]
    pub(super) fn new(
        caster: &'a Caster,
        (ty, (hits, holds_static)): (usize, (&'a mut [Option<Hit>], &'a mut [bool])),
    ) -> Self {
        Self {
            caster,
            ty: ty as u32,
            hits,
            holds_static,
        }
    }

    /// Casts the row's rays and returns their hits (the row's slice of the output).
    pub fn cast(self) -> &'a mut [Option<Hit>] {
        self.caster
            .cast_tile_row(self.ty, self.hits, Some(self.holds_static));
        self.hits
    }
}
