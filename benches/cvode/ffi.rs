//! The few SUNDIALS 6.x functions the CVODE benchmark calls (Debian 12's `libsundials-dev`
//! 6.4.1: double precision, 64-bit indices, `SUNContext`). Hand-written rather than generated:
//! this is all of it, and the bench is the only binary that links SUNDIALS (the `#[link]`
//! attributes below apply to this bench target alone, never to the FMU library).

use std::os::raw::{c_int, c_long, c_void};

pub type Real = f64;
/// `sunindextype` (SUNDIALS_INT64_T in sundials_config.h).
pub type Index = i64;
pub type Context = *mut c_void;
pub type NVector = *mut c_void;
pub type Matrix = *mut c_void;
pub type LinearSolver = *mut c_void;

pub type RhsFn = unsafe extern "C" fn(Real, NVector, NVector, *mut c_void) -> c_int;
pub type RootFn = unsafe extern "C" fn(Real, NVector, *mut Real, *mut c_void) -> c_int;
pub type JacFn = unsafe extern "C" fn(
    Real,
    NVector,
    NVector,
    Matrix,
    *mut c_void,
    NVector,
    NVector,
    NVector,
) -> c_int;

pub const CV_BDF: c_int = 2;
pub const CV_NORMAL: c_int = 1;
pub const CV_SUCCESS: c_int = 0;
pub const CV_TSTOP_RETURN: c_int = 1;
pub const CV_ROOT_RETURN: c_int = 2;

#[link(name = "sundials_cvode")]
extern "C" {
    pub fn SUNContext_Create(comm: *mut c_void, ctx: *mut Context) -> c_int;
    pub fn SUNContext_Free(ctx: *mut Context) -> c_int;
    pub fn CVodeCreate(lmm: c_int, ctx: Context) -> *mut c_void;
    pub fn CVodeInit(mem: *mut c_void, f: RhsFn, t0: Real, y0: NVector) -> c_int;
    pub fn CVodeReInit(mem: *mut c_void, t0: Real, y0: NVector) -> c_int;
    pub fn CVodeSVtolerances(mem: *mut c_void, reltol: Real, abstol: NVector) -> c_int;
    pub fn CVodeSetUserData(mem: *mut c_void, data: *mut c_void) -> c_int;
    pub fn CVodeSetLinearSolver(mem: *mut c_void, ls: LinearSolver, a: Matrix) -> c_int;
    pub fn CVodeSetJacFn(mem: *mut c_void, jac: JacFn) -> c_int;
    pub fn CVodeRootInit(mem: *mut c_void, nrtfn: c_int, g: RootFn) -> c_int;
    pub fn CVodeSetStopTime(mem: *mut c_void, tstop: Real) -> c_int;
    pub fn CVodeSetMaxNumSteps(mem: *mut c_void, mxsteps: c_long) -> c_int;
    pub fn CVode(
        mem: *mut c_void,
        tout: Real,
        yout: NVector,
        tret: *mut Real,
        itask: c_int,
    ) -> c_int;
    pub fn CVodeGetRootInfo(mem: *mut c_void, rootsfound: *mut c_int) -> c_int;
    pub fn CVodeGetNumSteps(mem: *mut c_void, n: *mut c_long) -> c_int;
    pub fn CVodeGetNumRhsEvals(mem: *mut c_void, n: *mut c_long) -> c_int;
    pub fn CVodeGetNumJacEvals(mem: *mut c_void, n: *mut c_long) -> c_int;
    pub fn CVodeFree(mem: *mut *mut c_void);
}

#[link(name = "sundials_nvecserial")]
extern "C" {
    pub fn N_VNew_Serial(length: Index, ctx: Context) -> NVector;
    pub fn N_VGetArrayPointer(v: NVector) -> *mut Real;
    pub fn N_VDestroy(v: NVector);
}

#[link(name = "sundials_sunmatrixdense")]
extern "C" {
    pub fn SUNDenseMatrix(m: Index, n: Index, ctx: Context) -> Matrix;
    pub fn SUNDenseMatrix_Data(a: Matrix) -> *mut Real;
    pub fn SUNMatDestroy(a: Matrix);
}

#[link(name = "sundials_sunlinsoldense")]
extern "C" {
    pub fn SUNLinSol_Dense(y: NVector, a: Matrix, ctx: Context) -> LinearSolver;
    pub fn SUNLinSolFree(ls: LinearSolver) -> c_int;
}
