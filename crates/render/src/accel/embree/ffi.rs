//! The part of Embree 3's C API (`embree3/rtcore*.h`, 3.13) that the Embree backend
//! uses, declared by hand: `build.rs` links `libembree3` and has checked that its
//! `rtcore_config.h` has the layout these types assume (`RTC_MAX_INSTANCE_LEVEL_COUNT`
//! 1, `RTC_MIN_WIDTH` 0). C enums are `unsigned int`-sized here, as on every ABI
//! Embree supports. Only `rtc.rs` calls these.

#![allow(non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// Opaque handles (`RTCDevice`, `RTCScene`, `RTCGeometry`).
#[repr(C)]
pub struct RTCDeviceTy {
    _opaque: [u8; 0],
}
#[repr(C)]
pub struct RTCSceneTy {
    _opaque: [u8; 0],
}
#[repr(C)]
pub struct RTCGeometryTy {
    _opaque: [u8; 0],
}
pub type RTCDevice = *mut RTCDeviceTy;
pub type RTCScene = *mut RTCSceneTy;
pub type RTCGeometry = *mut RTCGeometryTy;

/// `enum RTCError` (rtcore_device.h).
pub type RTCError = c_uint;
pub const RTC_ERROR_NONE: RTCError = 0;
pub const RTC_ERROR_UNKNOWN: RTCError = 1;
pub const RTC_ERROR_INVALID_ARGUMENT: RTCError = 2;
pub const RTC_ERROR_INVALID_OPERATION: RTCError = 3;
pub const RTC_ERROR_OUT_OF_MEMORY: RTCError = 4;
pub const RTC_ERROR_UNSUPPORTED_CPU: RTCError = 5;
pub const RTC_ERROR_CANCELLED: RTCError = 6;

/// `enum RTCGeometryType` (rtcore_geometry.h): the three sprig uses.
pub type RTCGeometryType = c_uint;
pub const RTC_GEOMETRY_TYPE_TRIANGLE: RTCGeometryType = 0;
pub const RTC_GEOMETRY_TYPE_CONE_LINEAR_CURVE: RTCGeometryType = 15;
pub const RTC_GEOMETRY_TYPE_SPHERE_POINT: RTCGeometryType = 50;

/// `enum RTCCurveFlags`: the segment has a left / right neighbour (no end caps).
pub const RTC_CURVE_FLAG_NEIGHBOR_LEFT: u32 = 1 << 0;
pub const RTC_CURVE_FLAG_NEIGHBOR_RIGHT: u32 = 1 << 1;

/// `enum RTCBufferType` (rtcore_buffer.h).
pub type RTCBufferType = c_uint;
pub const RTC_BUFFER_TYPE_INDEX: RTCBufferType = 0;
pub const RTC_BUFFER_TYPE_VERTEX: RTCBufferType = 1;
pub const RTC_BUFFER_TYPE_FLAGS: RTCBufferType = 32;

/// `enum RTCFormat` (rtcore_common.h).
pub type RTCFormat = c_uint;
pub const RTC_FORMAT_UCHAR: RTCFormat = 0x1001;
pub const RTC_FORMAT_UINT: RTCFormat = 0x5001;
pub const RTC_FORMAT_UINT3: RTCFormat = 0x5003;
pub const RTC_FORMAT_FLOAT3: RTCFormat = 0x9003;
pub const RTC_FORMAT_FLOAT4: RTCFormat = 0x9004;

/// `enum RTCIntersectContextFlags`.
pub type RTCIntersectContextFlags = c_uint;
pub const RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT: RTCIntersectContextFlags = 0;

/// `RTC_INVALID_GEOMETRY_ID`.
pub const RTC_INVALID_GEOMETRY_ID: c_uint = c_uint::MAX;

/// `struct RTCRay` (rtcore_ray.h), 16-byte aligned.
#[repr(C, align(16))]
#[derive(Debug, Clone, Copy)]
pub struct RTCRay {
    pub org_x: f32,
    pub org_y: f32,
    pub org_z: f32,
    pub tnear: f32,
    pub dir_x: f32,
    pub dir_y: f32,
    pub dir_z: f32,
    pub time: f32,
    pub tfar: f32,
    pub mask: c_uint,
    pub id: c_uint,
    pub flags: c_uint,
}

/// `struct RTCHit`, 16-byte aligned (one instance level).
#[repr(C, align(16))]
#[derive(Debug, Clone, Copy)]
pub struct RTCHit {
    pub Ng_x: f32,
    pub Ng_y: f32,
    pub Ng_z: f32,
    pub u: f32,
    pub v: f32,
    pub primID: c_uint,
    pub geomID: c_uint,
    pub instID: [c_uint; 1],
}

/// `struct RTCRayHit`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct RTCRayHit {
    pub ray: RTCRay,
    pub hit: RTCHit,
}

// The sizes C gives them (the streams' strides).
const _: () = assert!(std::mem::size_of::<RTCRay>() == 48);
const _: () = assert!(std::mem::size_of::<RTCHit>() == 32);
const _: () = assert!(std::mem::size_of::<RTCRayHit>() == 80);

/// `struct RTCRayN` / `struct RTCHitN`: structures of arrays of N lanes, read through
/// the header's accessors (`RTCRayN_dir_x(ray, N, i) = ((float*)ray)[4*N+i]`,
/// `RTCHitN_Ng_x(hit, N, i) = ((float*)hit)[i]`, …).
#[repr(C)]
pub struct RTCRayN {
    _opaque: [u8; 0],
}
#[repr(C)]
pub struct RTCHitN {
    _opaque: [u8; 0],
}

/// `struct RTCFilterFunctionNArguments` (rtcore_common.h).
#[repr(C)]
pub struct RTCFilterFunctionNArguments {
    pub valid: *mut c_int,
    pub geometryUserPtr: *mut c_void,
    pub context: *mut RTCIntersectContext,
    pub ray: *mut RTCRayN,
    pub hit: *mut RTCHitN,
    pub N: c_uint,
}

/// `RTCFilterFunctionN`.
pub type RTCFilterFunctionN = unsafe extern "C" fn(args: *const RTCFilterFunctionNArguments);

/// `struct RTCIntersectContext` with one instance level and no minimum width: flags,
/// the context's filter, the instance id stack.
#[repr(C)]
pub struct RTCIntersectContext {
    pub flags: RTCIntersectContextFlags,
    pub filter: Option<RTCFilterFunctionN>,
    pub instID: [c_uint; 1],
}

impl RTCIntersectContext {
    /// What the header's inline `rtcInitIntersectContext` sets: incoherent rays, no
    /// context filter, an empty instance stack.
    pub fn new() -> RTCIntersectContext {
        RTCIntersectContext {
            flags: RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT,
            filter: None,
            instID: [RTC_INVALID_GEOMETRY_ID],
        }
    }
}

unsafe extern "C" {
    pub fn rtcNewDevice(config: *const c_char) -> RTCDevice;
    pub fn rtcReleaseDevice(device: RTCDevice);
    pub fn rtcGetDeviceError(device: RTCDevice) -> RTCError;

    pub fn rtcNewScene(device: RTCDevice) -> RTCScene;
    pub fn rtcReleaseScene(scene: RTCScene);
    pub fn rtcAttachGeometry(scene: RTCScene, geometry: RTCGeometry) -> c_uint;
    pub fn rtcCommitScene(scene: RTCScene);

    pub fn rtcNewGeometry(device: RTCDevice, kind: RTCGeometryType) -> RTCGeometry;
    pub fn rtcReleaseGeometry(geometry: RTCGeometry);
    pub fn rtcCommitGeometry(geometry: RTCGeometry);
    pub fn rtcSetNewGeometryBuffer(
        geometry: RTCGeometry,
        kind: RTCBufferType,
        slot: c_uint,
        format: RTCFormat,
        byteStride: usize,
        itemCount: usize,
    ) -> *mut c_void;
    pub fn rtcSetGeometryUserData(geometry: RTCGeometry, ptr: *mut c_void);
    pub fn rtcSetGeometryIntersectFilterFunction(
        geometry: RTCGeometry,
        filter: Option<RTCFilterFunctionN>,
    );
    pub fn rtcSetGeometryOccludedFilterFunction(
        geometry: RTCGeometry,
        filter: Option<RTCFilterFunctionN>,
    );

    pub fn rtcIntersect1(
        scene: RTCScene,
        context: *mut RTCIntersectContext,
        rayhit: *mut RTCRayHit,
    );
    pub fn rtcOccluded1(scene: RTCScene, context: *mut RTCIntersectContext, ray: *mut RTCRay);
    pub fn rtcIntersect1M(
        scene: RTCScene,
        context: *mut RTCIntersectContext,
        rayhit: *mut RTCRayHit,
        M: c_uint,
        byteStride: usize,
    );
    pub fn rtcOccluded1M(
        scene: RTCScene,
        context: *mut RTCIntersectContext,
        ray: *mut RTCRay,
        M: c_uint,
        byteStride: usize,
    );
}
