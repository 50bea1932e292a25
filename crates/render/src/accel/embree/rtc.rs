//! A safe face on [`super::ffi`]: a [`Device`], [`Geometry`] filled through Embree's
//! own buffers, a [`Scene`] that once committed ([`CommittedScene`]) traces single rays
//! and streams from any thread. Each handle releases its Embree object when dropped
//! (Embree counts references: a scene keeps the geometries attached to it). All of
//! the backend's `unsafe` is here.

use super::ffi::*;
use std::ffi::{c_int, c_void};

/// Embree's error of the last call on a device, as a word.
pub struct Error(RTCError);

impl std::fmt::Debug for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self.0 {
            RTC_ERROR_NONE => "no error (a null handle)",
            RTC_ERROR_UNKNOWN => "unknown error",
            RTC_ERROR_INVALID_ARGUMENT => "invalid argument",
            RTC_ERROR_INVALID_OPERATION => "invalid operation",
            RTC_ERROR_OUT_OF_MEMORY => "out of memory",
            RTC_ERROR_UNSUPPORTED_CPU => "unsupported CPU",
            RTC_ERROR_CANCELLED => "cancelled",
            _ => "error",
        })
    }
}

pub struct Device(RTCDevice);

// SAFETY: Embree's API is thread-safe on a device (its objects are reference counted
// atomically); the handle is only passed to Embree.
unsafe impl Send for Device {}
// SAFETY: as for Send: `&Device` only creates objects, which Embree allows concurrently.
unsafe impl Sync for Device {}

impl Device {
    /// A device with Embree's default configuration.
    pub fn new() -> Result<Device, Error> {
        // SAFETY: a null config string asks for the defaults; a null device on failure
        // is checked, and rtcGetDeviceError(NULL) reads the thread's error.
        let device = unsafe { rtcNewDevice(std::ptr::null()) };
        if device.is_null() {
            // SAFETY: as above.
            return Err(Error(unsafe { rtcGetDeviceError(device) }));
        }
        Ok(Device(device))
    }

    fn error(&self) -> Error {
        // SAFETY: self.0 is a live device.
        Error(unsafe { rtcGetDeviceError(self.0) })
    }

    /// Checks a handle Embree returned: null means the call failed.
    fn check<T>(&self, handle: *mut T) -> Result<*mut T, Error> {
        if handle.is_null() {
            Err(self.error())
        } else {
            Ok(handle)
        }
    }

    pub fn scene(&self) -> Result<Scene, Error> {
        // SAFETY: self.0 is a live device; the result is checked.
        self.check(unsafe { rtcNewScene(self.0) }).map(Scene)
    }

    pub fn geometry(&self, kind: Kind) -> Result<Geometry, Error> {
        let kind = match kind {
            Kind::Triangle => RTC_GEOMETRY_TYPE_TRIANGLE,
            Kind::SpherePoint => RTC_GEOMETRY_TYPE_SPHERE_POINT,
            Kind::ConeLinearCurve => RTC_GEOMETRY_TYPE_CONE_LINEAR_CURVE,
        };
        // SAFETY: self.0 is a live device and `kind` one of Embree's geometry types.
        let geometry = self.check(unsafe { rtcNewGeometry(self.0, kind) })?;
        Ok(Geometry {
            handle: geometry,
            device: self.0,
        })
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: releases this handle's reference, once; objects made from the device
        // hold their own.
        unsafe { rtcReleaseDevice(self.0) }
    }
}

/// The geometry types sprig uses.
#[derive(Clone, Copy)]
pub enum Kind {
    Triangle,
    SpherePoint,
    ConeLinearCurve,
}

/// A buffer's role and the format of its items.
#[derive(Clone, Copy)]
pub enum Buffer {
    /// Vertices: 3 floats (triangle corners).
    Vertex3,
    /// Vertices with a radius: 4 floats (spheres, curve control points).
    Vertex4,
    /// Triangles' corner indices: 3 unsigned ints.
    Index3,
    /// A curve segment's first vertex: 1 unsigned int.
    Index1,
    /// Curve flags: one byte (the low one of a 4-byte item, Embree's least stride).
    Flags,
}

/// Plain data that a buffer's items may be read and written as.
pub trait Item: Copy {
    const SIZE: usize = std::mem::size_of::<Self>();
}
impl Item for [f32; 3] {}
impl Item for [f32; 4] {}
impl Item for [u32; 3] {}
impl Item for u32 {}

impl Buffer {
    /// The buffer type, format and item size Embree is told.
    fn describe(self) -> (RTCBufferType, RTCFormat, usize) {
        match self {
            Buffer::Vertex3 => (RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT3, 12),
            Buffer::Vertex4 => (RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT4, 16),
            Buffer::Index3 => (RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT3, 12),
            Buffer::Index1 => (RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT, 4),
            Buffer::Flags => (RTC_BUFFER_TYPE_FLAGS, RTC_FORMAT_UCHAR, 4),
        }
    }
}

/// A filter's view of the candidate hits Embree found for N rays.
pub struct Candidates<'a> {
    valid: &'a mut [c_int],
    /// The rays' SoA up to their directions (org, tnear, dir: 7 × N floats).
    ray: &'a [f32],
    /// The hits' SoA up to their geometric normals (3 × N floats).
    hit: &'a [f32],
}

impl Candidates<'_> {
    pub fn len(&self) -> usize {
        self.valid.len()
    }
    pub fn is_valid(&self, i: usize) -> bool {
        self.valid[i] != 0
    }
    /// Drops candidate `i`: Embree goes on looking past it.
    pub fn reject(&mut self, i: usize) {
        self.valid[i] = 0;
    }
    pub fn dir(&self, i: usize) -> [f32; 3] {
        let n = self.len();
        [
            self.ray[4 * n + i],
            self.ray[5 * n + i],
            self.ray[6 * n + i],
        ]
    }
    /// The unnormalized geometric normal.
    pub fn normal(&self, i: usize) -> [f32; 3] {
        let n = self.len();
        [self.hit[i], self.hit[n + i], self.hit[2 * n + i]]
    }
}

/// A filter of candidate hits.
pub type Filter = fn(&mut Candidates);

/// Calls the [`Filter`] stored as the geometry's user data.
unsafe extern "C" fn run_filter(args: *const RTCFilterFunctionNArguments) {
    // SAFETY: Embree calls a filter with valid arguments: `valid` holds N ints, `ray`
    // and `hit` N-lane structures of arrays (12 and 8 + instance-level float-sized
    // fields); nothing else touches them during the call.
    let (filter, candidates) = unsafe {
        let a = &*args;
        let n = a.N as usize;
        (
            // Only set_filter sets the user data: to a Filter.
            std::mem::transmute::<*mut c_void, Filter>(a.geometryUserPtr),
            Candidates {
                valid: std::slice::from_raw_parts_mut(a.valid, n),
                ray: std::slice::from_raw_parts(a.ray as *const f32, 7 * n),
                hit: std::slice::from_raw_parts(a.hit as *const f32, 3 * n),
            },
        )
    };
    let mut candidates = candidates;
    filter(&mut candidates);
}

/// A geometry being filled; [`Geometry::commit`] it before attaching it.
pub struct Geometry {
    handle: RTCGeometry,
    /// The device it was made on (kept alive by the geometry), for its errors.
    device: RTCDevice,
}

impl Geometry {
    /// A new buffer of `count` items owned by the geometry, to fill.
    pub fn buffer<T: Item>(&mut self, buffer: Buffer, count: usize) -> Result<&mut [T], Error> {
        let (kind, format, stride) = buffer.describe();
        assert_eq!(T::SIZE, stride, "a buffer's items have its stride");
        // SAFETY: self.handle is live; Embree allocates count × stride bytes (16-byte
        // aligned, padded for its vector loads) that live as long as the geometry.
        let data = unsafe { rtcSetNewGeometryBuffer(self.handle, kind, 0, format, stride, count) };
        if data.is_null() {
            // SAFETY: the device outlives the geometry, which references it.
            return Err(Error(unsafe { rtcGetDeviceError(self.device) }));
        }
        // SAFETY: `data` points to count items of T's size, aligned beyond T's alignment
        // (≤ 4); zeroing them first makes them initialized (every T is plain numbers, for
        // which zero bits are valid); the slice borrows `self`, so the buffer outlives it.
        Ok(unsafe {
            std::ptr::write_bytes(data.cast::<u8>(), 0, count * stride);
            std::slice::from_raw_parts_mut(data.cast::<T>(), count)
        })
    }

    /// The filter of candidate hits for both closest-hit and occlusion queries.
    pub fn set_filter(&mut self, filter: Filter) {
        // SAFETY: self.handle is live; the user data is a function pointer (valid
        // forever) that run_filter turns back into a Filter.
        unsafe {
            rtcSetGeometryUserData(self.handle, filter as *mut c_void);
            rtcSetGeometryIntersectFilterFunction(self.handle, Some(run_filter));
            rtcSetGeometryOccludedFilterFunction(self.handle, Some(run_filter));
        }
    }

    pub fn commit(self) -> CommittedGeometry {
        // SAFETY: self.handle is live.
        unsafe { rtcCommitGeometry(self.handle) };
        CommittedGeometry(self)
    }
}

impl Drop for Geometry {
    fn drop(&mut self) {
        // SAFETY: releases this handle's reference, once (a scene holds its own).
        unsafe { rtcReleaseGeometry(self.handle) }
    }
}

/// A committed geometry, ready to attach.
pub struct CommittedGeometry(Geometry);

/// A scene being assembled.
pub struct Scene(RTCScene);

impl Scene {
    /// Attaches a geometry (the scene keeps a reference); its geometry id.
    pub fn attach(&mut self, geometry: &CommittedGeometry) -> u32 {
        // SAFETY: both handles are live and the geometry committed.
        unsafe { rtcAttachGeometry(self.0, geometry.0.handle) }
    }

    /// Builds the scene's acceleration structure.
    pub fn commit(self) -> CommittedScene {
        // SAFETY: self.0 is live, and no query can run on it before it is committed
        // (only CommittedScene traces).
        unsafe { rtcCommitScene(self.0) };
        CommittedScene(self)
    }
}

impl Drop for Scene {
    fn drop(&mut self) {
        // SAFETY: releases this handle's reference, once.
        unsafe { rtcReleaseScene(self.0) }
    }
}

/// A committed scene: traced by any number of threads at once.
pub struct CommittedScene(Scene);

// SAFETY: a committed, unmodified Embree scene may be traced from any thread, also
// concurrently (Embree's documented model); nothing here modifies it.
unsafe impl Send for CommittedScene {}
// SAFETY: as for Send.
unsafe impl Sync for CommittedScene {}

/// A ray from `origin` along `dir` with t in [tnear, tfar], all masks, time 0.
pub fn ray(origin: [f32; 3], dir: [f32; 3], tnear: f32, tfar: f32) -> RTCRay {
    RTCRay {
        org_x: origin[0],
        org_y: origin[1],
        org_z: origin[2],
        tnear,
        dir_x: dir[0],
        dir_y: dir[1],
        dir_z: dir[2],
        time: 0.0,
        tfar,
        mask: u32::MAX,
        id: 0,
        flags: 0,
    }
}

/// A closest-hit query of a ray: no hit yet.
pub fn ray_hit(ray: RTCRay) -> RTCRayHit {
    RTCRayHit {
        ray,
        hit: RTCHit {
            Ng_x: 0.0,
            Ng_y: 0.0,
            Ng_z: 0.0,
            u: 0.0,
            v: 0.0,
            primID: RTC_INVALID_GEOMETRY_ID,
            geomID: RTC_INVALID_GEOMETRY_ID,
            instID: [RTC_INVALID_GEOMETRY_ID],
        },
    }
}

/// The geometry id of a hit, if the ray hit anything.
pub fn hit_geometry(hit: &RTCHit) -> Option<u32> {
    (hit.geomID != RTC_INVALID_GEOMETRY_ID).then_some(hit.geomID)
}

impl CommittedScene {
    /// The closest hit: fills `rh.hit` and sets `rh.ray.tfar` to its distance.
    pub fn intersect(&self, rh: &mut RTCRayHit) {
        let mut ctx = RTCIntersectContext::new();
        // SAFETY: the scene is committed; ctx and rh are valid for the call (RTCRayHit
        // has C's layout and alignment).
        unsafe { rtcIntersect1(self.0.0, &mut ctx, rh) }
    }

    /// Whether anything blocks the ray (Embree then sets its tfar to −∞).
    pub fn occluded(&self, ray: &mut RTCRay) -> bool {
        let mut ctx = RTCIntersectContext::new();
        // SAFETY: as in intersect.
        unsafe { rtcOccluded1(self.0.0, &mut ctx, ray) };
        ray.tfar == f32::NEG_INFINITY
    }

    /// Closest hits of a stream of rays (`rtcIntersect1M`).
    pub fn intersect_stream(&self, rays: &mut [RTCRayHit]) {
        let mut ctx = RTCIntersectContext::new();
        for chunk in rays.chunks_mut(u32::MAX as usize) {
            // SAFETY: the scene is committed; `chunk` holds chunk.len() contiguous
            // RTCRayHits at their size's stride.
            unsafe {
                rtcIntersect1M(
                    self.0.0,
                    &mut ctx,
                    chunk.as_mut_ptr(),
                    chunk.len() as u32,
                    std::mem::size_of::<RTCRayHit>(),
                )
            }
        }
    }

    /// Occlusion of a stream of rays (`rtcOccluded1M`): a blocked ray's tfar is −∞.
    pub fn occluded_stream(&self, rays: &mut [RTCRay]) {
        let mut ctx = RTCIntersectContext::new();
        for chunk in rays.chunks_mut(u32::MAX as usize) {
            // SAFETY: as in intersect_stream, for RTCRays.
            unsafe {
                rtcOccluded1M(
                    self.0.0,
                    &mut ctx,
                    chunk.as_mut_ptr(),
                    chunk.len() as u32,
                    std::mem::size_of::<RTCRay>(),
                )
            }
        }
    }
}

/// Flushes denormals to zero on this thread (FTZ and DAZ of the SSE control register),
/// as Embree advises for speed; nothing elsewhere.
pub fn flush_denormals() {
    #[cfg(any(target_arch = "x86", target_arch = "x86_64"))]
    {
        let mut csr: u32 = 0;
        // SAFETY: stmxcsr stores the 32-bit MXCSR to `csr`; ldmxcsr loads it back with
        // FTZ (bit 15) and DAZ (bit 6) set, valid bits on every SSE2 CPU.
        unsafe {
            std::arch::asm!("stmxcsr [{}]", in(reg) &mut csr, options(nostack, preserves_flags));
            csr |= 0x8000 | 0x0040;
            std::arch::asm!("ldmxcsr [{}]", in(reg) &csr, options(nostack, readonly, preserves_flags));
        }
    }
}
