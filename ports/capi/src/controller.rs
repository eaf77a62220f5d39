//! The controller in the caller's memory, and the one place where its self-references are built.
//!
//! [`Controller`] holds everything the agent needs: the parsed domain, mapping and model (which borrow
//! the caller's texts), the Planning Reactor's memory and validator, the executives and their devices,
//! the Commanding reactor and its mailbox, the checkpoint's memory over the caller's NVM buffer, and
//! the agent, whose reactors borrow the rest; the core's builder (`gotcha_core::agent::controller`)
//! assembles them in place, as on the host and the images. It never moves: the caller promises
//! (`gotcha.h`) that the buffer stays where it is, unfreed, and that the texts and the NVM buffer
//! outlive it, which is what makes the `'static` borrows below sound.
//!
//! Aliasing discipline. Once loaded, the agent holds the only `&mut` to the reactors and to the NVM
//! memory, the reactors the only `&mut` to what they own; nothing else ever makes a reference to those
//! fields (nor to the whole controller). The fields the C calls reach from outside (`board`, `mailbox`)
//! are `RefCell`s shared by reference with the devices and the Commanding reactor; the header words
//! (`magic`, `state`, `busy`) are read and written through the raw pointer only.

use crate::platform::{Board, CDevice, CFunctions, MAX_EXECUTIVES};
use core::cell::RefCell;
use core::ffi::c_void;
use core::mem::{MaybeUninit, align_of, size_of};
use core::ptr::{addr_of, addr_of_mut};
use gotcha_core::agent::commanding::Mailbox;
use gotcha_core::agent::controller::{self, LoadError, Parsed, Reactors, Texts};
use gotcha_core::agent::planning::{Config, PlanningMemory, PlanningReactor};
use gotcha_core::agent::pus::PacketWriter;
use gotcha_core::agent::{Agent, AgentError, Tick};
use gotcha_core::plan::validate::Validator;
use gotcha_core::port::NvmMemory;
use gotcha_core::tc::{Keyring, Level};
use gotcha_core::time::Duration;
use heapless::Vec;

/// "gotcha", then the layout version: a buffer that was never given to `gotcha_init` (or was
/// overwritten) is refused rather than used.
const MAGIC: u64 = u64::from_be_bytes(*b"gotcha\x00\x01");

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u32)]
pub enum State {
    /// Zeroed, mailbox and board ready; the domain is not loaded yet (a failed load leaves it here).
    Initialised = 1,
    /// The agent runs.
    Loaded = 2,
}

/// Everything of one controller. Its size and alignment are `GOTCHA_MEM_SIZE` and `GOTCHA_MEM_ALIGN`.
pub struct Controller {
    magic: u64,
    state: State,
    /// Set while a provided function runs: a required function calling back in is refused.
    busy: bool,
    board: RefCell<Board>,
    mailbox: RefCell<Mailbox>,
    functions: CFunctions,
    /// Zeroable: valid from `gotcha_init`'s zeroing on.
    mem: PlanningMemory,
    validator: Validator,
    /// The parsed domain, mapping and model: slots the builder writes (zeroed: valid, unwritten).
    parsed: Parsed<'static>,
    // Written by `load`, in this order; each borrows the ones before it.
    /// The executive timelines, in mapping order, read by `gotcha_observe`.
    timelines: MaybeUninit<Vec<&'static str, MAX_EXECUTIVES>>,
    devices: MaybeUninit<Vec<CDevice, MAX_EXECUTIVES>>,
    planning: MaybeUninit<PlanningReactor<'static>>,
    /// The executives and the Commanding reactor.
    reactors: MaybeUninit<Reactors<'static>>,
    /// The checkpoint's memory over the caller's NVM buffer, when one was given.
    nvm: MaybeUninit<NvmMemory<'static>>,
    agent: MaybeUninit<Agent<'static>>,
    /// Makes the telemetry's space packets, counting them from the load on (plain integers: valid
    /// zeroed).
    packets: PacketWriter,
}

/// Alignment of the buffer `gotcha_init` takes: 16 on every target (the controller's own, 16 where
/// `i128` is 16-aligned as on x86_64, 8 on 32-bit targets, divides it).
pub const GOTCHA_MEM_ALIGN: usize = 16;
/// Bytes of the buffer `gotcha_init` takes: the controller's size, rounded up to the alignment.
pub const GOTCHA_MEM_SIZE: usize = size_of::<Controller>().next_multiple_of(GOTCHA_MEM_ALIGN);
/// `u64` words of [`gotcha_mem`].
pub const GOTCHA_MEM_WORDS: usize = GOTCHA_MEM_SIZE / 8;

/// Storage for one controller, for C to allocate (`static struct gotcha_mem mem;`): opaque, of
/// `GOTCHA_MEM_SIZE` bytes, aligned to `GOTCHA_MEM_ALIGN`.
#[repr(C, align(16))]
#[allow(non_camel_case_types)]
pub struct gotcha_mem {
    pub opaque: [u64; GOTCHA_MEM_WORDS],
}

// The exported storage is exactly the controller's, rounded up, whatever the capacity profile and target.
const _: () = assert!(size_of::<gotcha_mem>() == GOTCHA_MEM_SIZE && size_of::<gotcha_mem>() >= size_of::<Controller>());
const _: () = assert!(align_of::<gotcha_mem>() == GOTCHA_MEM_ALIGN);
const _: () = assert!(GOTCHA_MEM_ALIGN.is_multiple_of(align_of::<Controller>()));

/// `GOTCHA_MEM_SIZE` and `GOTCHA_MEM_ALIGN` as data in the library, from which `check-header` writes
/// `gotcha_layout.h` for each target without running code there.
/// cbindgen:ignore
#[unsafe(no_mangle)]
#[used]
pub static gotcha_layout: [u32; 2] = [GOTCHA_MEM_SIZE as u32, GOTCHA_MEM_ALIGN as u32];

/// Why a call could not get at the controller.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Access {
    Null,
    Misaligned,
    TooSmall,
    NotInitialised,
    NotLoaded,
    AlreadyLoaded,
    Reentered,
}

/// How the controller runs.
pub struct Setup {
    pub tick: Duration,
    pub level: Level,
    pub validate: bool,
    /// The caller's memory that survives a processor reset (two checkpoint slots), if any.
    pub nvm: Option<&'static mut [u8]>,
    /// The tick the platform's clock is at: where a restored agent resumes.
    pub now: Tick,
    /// Who may command: the provisioned keys.
    pub keys: Keyring,
}

/// Zeroes `len` bytes at `mem` and makes them an initialised, not yet loaded controller.
///
/// # Errors
/// [`Access::Null`], [`Access::Misaligned`], [`Access::TooSmall`].
///
/// # Safety
/// `mem` is null or points to `len` writable bytes that no other code uses while the controller lives.
pub unsafe fn init(mem: *mut c_void, len: usize) -> Result<(), Access> {
    if mem.is_null() {
        return Err(Access::Null);
    }
    if !(mem as usize).is_multiple_of(GOTCHA_MEM_ALIGN) {
        return Err(Access::Misaligned);
    }
    if len < size_of::<Controller>() {
        return Err(Access::TooSmall);
    }
    let p = mem.cast::<Controller>();
    // SAFETY: `p` is non-null, aligned and has room for a `Controller` (checked above), writable and
    // ours by the caller's promise. After zeroing, the `Zeroable` fields (`mem`, `validator`) and the
    // plain ones are valid; the `RefCell`s are written next, the `MaybeUninit`s wait for `load`. Only
    // raw field pointers are used: no reference to the whole controller is made.
    unsafe {
        core::ptr::write_bytes(p, 0, 1);
        addr_of_mut!((*p).board).write(RefCell::new(Board::new()));
        addr_of_mut!((*p).mailbox).write(RefCell::new(Mailbox::new()));
        addr_of_mut!((*p).state).write(State::Initialised);
        addr_of_mut!((*p).busy).write(false);
        addr_of_mut!((*p).magic).write(MAGIC);
    }
    Ok(())
}

/// One call's access to an initialised controller; it marks the controller busy until dropped.
pub struct Handle {
    p: *mut Controller,
}

impl Handle {
    /// The controller at `ctl`, in `want` state or any when `None`.
    ///
    /// # Errors
    /// [`Access`]: null, misaligned, never initialised, in the wrong state, or called back from a
    /// required function.
    ///
    /// # Safety
    /// `ctl` is null or a buffer given to `gotcha_init` (or at least `GOTCHA_MEM_SIZE` readable bytes),
    /// not moved or freed since, and the controller's texts are still alive.
    pub unsafe fn enter(ctl: *mut c_void, want: Option<State>) -> Result<Handle, Access> {
        if ctl.is_null() {
            return Err(Access::Null);
        }
        if !(ctl as usize).is_multiple_of(GOTCHA_MEM_ALIGN) {
            return Err(Access::Misaligned);
        }
        let p = ctl.cast::<Controller>();
        // SAFETY: `p` is aligned and readable for a `Controller` by the caller's promise; the header
        // words are plain integers (a buffer never initialised fails the magic check).
        let (magic, state, busy) = unsafe {
            let magic = addr_of!((*p).magic).read();
            if magic != MAGIC {
                return Err(Access::NotInitialised);
            }
            (magic, addr_of!((*p).state).read(), addr_of!((*p).busy).read())
        };
        debug_assert_eq!(magic, MAGIC);
        if busy {
            return Err(Access::Reentered);
        }
        match (want, state) {
            (Some(State::Loaded), State::Initialised) => return Err(Access::NotLoaded),
            (Some(State::Initialised), State::Loaded) => return Err(Access::AlreadyLoaded),
            _ => {}
        }
        // SAFETY: as above; the flag is cleared by `drop`.
        unsafe { addr_of_mut!((*p).busy).write(true) };
        Ok(Handle { p })
    }

    fn state(&self) -> State {
        // SAFETY: `p` is an initialised controller (checked by `enter`); a plain read of a header word.
        unsafe { addr_of!((*self.p).state).read() }
    }

    /// The mailbox the Commanding reactor reads.
    pub fn mailbox(&self) -> &RefCell<Mailbox> {
        // SAFETY: written by `init`; only ever shared (the Commanding reactor holds `&` too).
        unsafe { &*addr_of!((*self.p).mailbox) }
    }

    /// What the functional layer reported, per executive timeline.
    pub fn board(&self) -> &RefCell<Board> {
        // SAFETY: written by `init`; only ever shared (the devices hold `&` too).
        unsafe { &*addr_of!((*self.p).board) }
    }

    /// The executive timelines, once loaded.
    pub fn timelines(&self) -> Option<&[&'static str]> {
        // SAFETY: written by `load` before the state becomes `Loaded`, never written again; only
        // ever shared.
        (self.state() == State::Loaded)
            .then(|| unsafe { (*addr_of!((*self.p).timelines)).assume_init_ref() }.as_slice())
    }

    /// The agent, once loaded.
    pub fn agent(&mut self) -> Option<&mut Agent<'static>> {
        self.agent_and_packets().map(|(agent, _)| agent)
    }

    /// The agent and the writer of its telemetry's packets, once loaded.
    pub fn agent_and_packets(&mut self) -> Option<(&mut Agent<'static>, &mut PacketWriter)> {
        // SAFETY: both written by `load` before the state becomes `Loaded`. Nothing else makes a
        // reference to their fields, and `&mut self` makes these unique within the call.
        (self.state() == State::Loaded).then(|| unsafe {
            ((*addr_of_mut!((*self.p).agent)).assume_init_mut(), &mut *addr_of_mut!((*self.p).packets))
        })
    }

    /// Parses the texts and builds the agent in place with the core's builder: the Planning Reactor, one
    /// executive per executive timeline of the domain (`controller::executive_timelines`, over
    /// [`CDevice`]s), the Commanding reactor; then, with an NVM buffer, restores the newest checkpoint
    /// or cold-starts (`Agent::recover`, which logs `Restored` or `ColdStart`).
    ///
    /// # Errors
    /// [`LoadError`]; the controller stays initialised and another load may be tried.
    pub fn load(&mut self, texts: &Texts<'static>, setup: Setup) -> Result<(), LoadError> {
        if self.state() != State::Initialised {
            return Err(LoadError::Agent(AgentError::InitFailed { reactor: 0 }));
        }
        let p = self.p;
        // SAFETY: the one place where the controller's self-references are made. `p` is an initialised
        // controller in memory that, by the caller's promise (gotcha.h), never moves and is not freed
        // while in use, holding texts that outlive it: so its fields may be borrowed for `'static`.
        // Each field below is borrowed once here, mutably only by the one that owns it from then on
        // (the agent its reactors and the NVM memory, a reactor its parts), and nothing else makes a
        // reference to it (see the module's aliasing discipline). A field is written before it is
        // borrowed; a failed load returns with the state still `Initialised`, so no borrow made here
        // outlives it: the next load writes every field again (none needs dropping: no heap, no
        // resources).
        unsafe {
            let parsed: &'static mut Parsed<'static> = &mut *addr_of_mut!((*p).parsed);
            let functions: &'static mut CFunctions = &mut *addr_of_mut!((*p).functions);
            let mem: &'static mut PlanningMemory = &mut *addr_of_mut!((*p).mem);
            let built = controller::planning(texts, parsed, functions, mem, Config::default())?;
            let (mapping, model) = (built.mapping, built.model);
            let planning = match setup.validate {
                true => built.reactor.with_validator(&mut *addr_of_mut!((*p).validator)),
                false => built.reactor,
            };
            let planning = (*addr_of_mut!((*p).planning)).write(planning);

            let timelines = (*addr_of_mut!((*p).timelines)).write(controller::executive_timelines(mapping, model)?);
            let board: &'static RefCell<Board> = &*addr_of!((*p).board);
            let devices = (*addr_of_mut!((*p).devices)).write(Vec::new());
            for (index, &timeline) in timelines.iter().enumerate() {
                let _ = devices.push(CDevice { index, timeline, board });
            }
            let mailbox: &'static RefCell<Mailbox> = &*addr_of!((*p).mailbox);
            let reactors = (*addr_of_mut!((*p).reactors)).write(Reactors::new(mailbox, setup.level, setup.keys));
            for d in devices.iter_mut() {
                let name = d.timeline;
                reactors.executive(name, d)?;
            }
            addr_of_mut!((*p).packets).write(PacketWriter::new(setup.tick));
            let agent = (*addr_of_mut!((*p).agent)).write(Agent::new(setup.tick));
            agent.start_at(setup.now);
            reactors.attach(planning, agent)?;
            if let Some(bytes) = setup.nvm {
                let nvm = (*addr_of_mut!((*p).nvm)).write(NvmMemory::new(bytes));
                agent.recover(nvm, texts.fingerprint());
            }
            addr_of_mut!((*p).state).write(State::Loaded);
        }
        Ok(())
    }
}

impl Drop for Handle {
    fn drop(&mut self) {
        // SAFETY: `p` is the initialised controller `enter` checked; a plain write of a header word.
        unsafe { addr_of_mut!((*self.p).busy).write(false) };
    }
}
