//! Progressive, tile-parallel rendering: passes of growing sample counts over 16×16 tiles
//! with rayon; after each pass the caller hears how far it got and may stop it (Ctrl-C, a
//! time limit). Each pixel's samples are summed in a fixed order, so the image is the same
//! for any number of threads.

use crate::camera::RayCamera;
use crate::film::Film;
use crate::integrator::Integrator;
use crate::math::Vec3;
use crate::sampler::PixelSampler;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

const TILE: u32 = 16;
/// Paths traced together.
const BATCH: usize = 512;

#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Samples per pixel done (every pixel has at least this many).
    pub samples: u32,
    pub target: u32,
    pub rays: u64,
    pub elapsed: Duration,
}

#[derive(Debug, Clone, Copy)]
pub struct Schedule {
    pub spp: u32,
    pub seed: u32,
    pub time_limit: Option<Duration>,
    /// Only these rows, `[first, end)` (a tile of a shared render).
    pub rows: Option<(u32, u32)>,
}

/// A tent filter of radius one pixel, sampled by inversion (filter importance sampling:
/// every sample has weight one and stays in its pixel's sum).
fn tent(u: f32) -> f32 {
    if u < 0.5 {
        (2.0 * u).sqrt() - 1.0
    } else {
        1.0 - (2.0 - 2.0 * u).sqrt()
    }
}

struct Tile {
    x0: u32,
    y0: u32,
    x1: u32,
    y1: u32,
}

/// The 16×16 tiles of the rows `[r0, r1)` (cut at the rows; a pixel's samples do not
/// depend on its tile).
fn tiles(w: u32, (r0, r1): (u32, u32)) -> Vec<Tile> {
    let mut out = Vec::new();
    for y0 in (r0..r1).step_by(TILE as usize) {
        for x0 in (0..w).step_by(TILE as usize) {
            out.push(Tile {
                x0,
                y0,
                x1: (x0 + TILE).min(w),
                y1: (y0 + TILE).min(r1),
            });
        }
    }
    out
}

/// Renders into `film` (which may already hold samples: rendering continues from its
/// counts). Stops early when `cancel` is set or the time limit passes; `progress` is called
/// after every pass.
pub fn render(
    integrator: &Integrator,
    camera: &RayCamera,
    film: &mut Film,
    schedule: &Schedule,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(&Progress),
) {
    render_observed(integrator, camera, film, schedule, cancel, &mut |p, _| {
        progress(p)
    });
}

/// [`render`], `progress` also shown the film after every pass: so that a viewer can show
/// each pass as it finishes (the passes and their sums are those of [`render`], so the
/// last film is the same).
pub fn render_observed(
    integrator: &Integrator,
    camera: &RayCamera,
    film: &mut Film,
    schedule: &Schedule,
    cancel: &AtomicBool,
    progress: &mut dyn FnMut(&Progress, &Film),
) {
    let t0 = Instant::now();
    let (w, h) = (film.width, film.height);
    let rows = schedule.rows.map_or((0, h), |(a, b)| (a.min(h), b.min(h)));
    let all = tiles(w, rows);
    let mut done = film.sample_range_rows(rows).0;
    let mut rays = 0u64;
    let mut pass = 1u32;
    let stop =
        || cancel.load(Ordering::Relaxed) || schedule.time_limit.is_some_and(|l| t0.elapsed() >= l);
    // No pixels (an empty band of rows): nothing to sample, and no sample count would
    // ever reach the target.
    while done < schedule.spp && !all.is_empty() && !stop() {
        let n = pass.min(schedule.spp - done);
        let results: Vec<Option<(Vec<[f64; 3]>, u64)>> = all
            .par_iter()
            // A batch and the pixel sums kept for the tiles of one worker (see
            // `integrator::Scratch` for why buffers are not allocated per tile).
            .map_init(
                || (Vec::with_capacity(BATCH), Vec::new()),
                |(batch, acc), t| {
                    if stop() {
                        return None;
                    }
                    integrator.prepare_thread();
                    let mut tile_rays = 0u64;
                    // The tile's samples for this pass are traced BATCH at a time (a batch
                    // grows while it runs where paths split: leaf `samples`) and summed per
                    // pixel in sample order, whatever the batching.
                    acc.clear();
                    acc.resize(((t.x1 - t.x0) * (t.y1 - t.y0)) as usize, Vec3::ZERO);
                    batch.clear();
                    let mut first = 0;
                    let mut trace = |batch: &mut Vec<_>, first: usize| {
                        integrator.radiance_batch(batch, &mut tile_rays);
                        for (j, p) in batch.iter().enumerate() {
                            // A NaN or infinite sample would poison the pixel; drop it.
                            if p.l.is_finite() {
                                acc[(first + j) / n as usize] += p.l;
                            }
                        }
                        batch.clear();
                    };
                    for y in t.y0..t.y1 {
                        for x in t.x0..t.x1 {
                            let pixel = y * w + x;
                            for k in done..done + n {
                                let mut s = PixelSampler::new(pixel, k, schedule.seed);
                                let [fx, fy, _, _] = s.next4();
                                let (px, py) =
                                    (x as f32 + 0.5 + tent(fx), y as f32 + 0.5 + tent(fy));
                                let (o, d) = camera.ray(px, py);
                                batch.push(integrator.start(o, d, s));
                                if batch.len() == BATCH {
                                    trace(batch, first);
                                    first += BATCH;
                                }
                            }
                        }
                    }
                    trace(batch, first);
                    let sums = acc
                        .iter()
                        .map(|a| [a.x as f64, a.y as f64, a.z as f64])
                        .collect::<Vec<_>>();
                    Some((sums, tile_rays))
                },
            )
            .collect();
        for (t, r) in all.iter().zip(results) {
            let Some((sums, tile_rays)) = r else {
                continue;
            };
            rays += tile_rays;
            let mut k = 0;
            for y in t.y0..t.y1 {
                for x in t.x0..t.x1 {
                    let i = (y * w + x) as usize;
                    for (f, s) in film.sum[i].iter_mut().zip(sums[k]) {
                        *f += s;
                    }
                    film.count[i] += n;
                    k += 1;
                }
            }
        }
        done = film.sample_range_rows(rows).0;
        progress(
            &Progress {
                samples: done,
                target: schedule.spp,
                rays,
                elapsed: t0.elapsed(),
            },
            film,
        );
        pass = (pass * 2).min(16);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tent_samples_stay_within_one_pixel_and_peak_at_the_centre() {
        let mut near = 0;
        for i in 0..1000 {
            let x = tent((i as f32 + 0.5) / 1000.0);
            assert!((-1.0..=1.0).contains(&x));
            if x.abs() < 0.5 {
                near += 1;
            }
        }
        // ∫_{-1/2}^{1/2} tent = 3/4.
        assert!((near as f32 / 1000.0 - 0.75).abs() < 0.01);
    }
}
