//! embedded-hal adapters: a real functional layer under gotcha's executive reactors. Each adapter
//! implements [`gotcha_core::port::Device`] for one timeline over embedded-hal 1.0 traits, so that any
//! HAL (a chip's PWM timers and GPIO) drives the rover:
//!
//! - [`Ptu`]: the pan-tilt unit (`PTU` timeline, `PointingTo(hP-T)`) as two hobby servos through
//!   [`SetDutyCycle`]: degrees map linearly to a pulse width, the pulse width to a duty cycle. A servo
//!   reports nothing back, so the slew is timed: `(|dpan| + |dtilt|) / degrees_per_second` seconds
//!   (the rover domain's `ptu_time`), then the state is `At(hP-T)`.
//! - [`Camera`]: the camera trigger (`Camera` timeline, `TakingPicture(fN)`) as an [`OutputPin`]
//!   pulse timed with [`DelayNs`], then `exposure` of busy time before `Idle`.
//!
//! Both keep the port's contract: `command` returns at once (the PTU only sets duty cycles; the
//! trigger pulse is microseconds), `state` is monotonic in `now` and reports an accepted activity at
//! least once. A HAL error makes the device `Failed` until its next command.
#![no_std]
#![cfg_attr(test, allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::indexing_slicing))]

use embedded_hal::delay::DelayNs;
use embedded_hal::digital::OutputPin;
use embedded_hal::pwm::SetDutyCycle;
use gotcha_core::grid::CellName;
use gotcha_core::port::{Device, DeviceError};
use gotcha_core::time::{Duration, Time};
use gotcha_core::value::Value;

// Flight adapters over the flight core: never the ground capacities, whatever else the build holds.
const _: () = assert!(matches!(gotcha_core::limits::PROFILE, gotcha_core::limits::Profile::Flight));

/// `h35-45` -> (35, 45), `h-175--60` -> (-175, -60).
fn heading(name: &str) -> Option<(i32, i32)> {
    let (pan, tilt) = gotcha_core::grid::cell(name).filter(|_| name.starts_with('h'))?;
    Some((pan.try_into().ok()?, tilt.try_into().ok()?))
}

fn value(state: &str, arg: Option<&str>) -> Value {
    let args: &[&str] = match &arg {
        Some(a) => core::slice::from_ref(a),
        None => &[],
    };
    Value::new(state, args).unwrap_or_default()
}

/// How one servo maps degrees to its PWM channel's duty cycle.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Servo {
    /// The angles the servo reaches, degrees.
    pub min_degrees: i32,
    pub max_degrees: i32,
    /// The pulse widths at those angles, microseconds (1000 and 2000 for most hobby servos).
    pub min_pulse_us: u32,
    pub max_pulse_us: u32,
    /// The PWM period, microseconds (20000 at 50 Hz).
    pub period_us: u32,
}

impl Servo {
    /// A 50 Hz servo with 1 to 2 ms pulses over `min..=max` degrees.
    pub const fn standard(min_degrees: i32, max_degrees: i32) -> Servo {
        Servo { min_degrees, max_degrees, min_pulse_us: 1000, max_pulse_us: 2000, period_us: 20_000 }
    }

    /// The duty cycle for `degrees` on a channel whose full duty is `max_duty`; `None` outside the range.
    pub fn duty(&self, degrees: i32, max_duty: u16) -> Option<u16> {
        if degrees < self.min_degrees || degrees > self.max_degrees || self.period_us == 0 {
            return None;
        }
        let span = i64::from(self.max_degrees) - i64::from(self.min_degrees);
        let pulse_span = i64::from(self.max_pulse_us) - i64::from(self.min_pulse_us);
        let offset = i64::from(degrees) - i64::from(self.min_degrees);
        let pulse = i64::from(self.min_pulse_us) + if span == 0 { 0 } else { offset * pulse_span / span };
        let duty = pulse * i64::from(max_duty) / i64::from(self.period_us);
        u16::try_from(duty).ok().filter(|&d| d <= max_duty)
    }
}

/// A slew under way.
#[derive(Clone, Copy)]
struct Slew {
    target: (i32, i32),
    end: Time,
    shown: bool,
}

/// The pan-tilt unit as two servos: the `PTU` timeline's device.
pub struct Ptu<P, T> {
    pan: P,
    tilt: T,
    pan_servo: Servo,
    tilt_servo: Servo,
    degrees_per_second: u32,
    at: (i32, i32),
    slew: Option<Slew>,
    failed: bool,
}

impl<P: SetDutyCycle, T: SetDutyCycle> Ptu<P, T> {
    /// A PTU believed at `at` (pan, tilt degrees), slewing `degrees_per_second` of pan plus tilt.
    pub fn new(pan: P, tilt: T, servos: (Servo, Servo), degrees_per_second: u32, at: (i32, i32)) -> Self {
        Ptu { pan, tilt, pan_servo: servos.0, tilt_servo: servos.1, degrees_per_second, at, slew: None, failed: false }
    }

    /// The PWM channels back.
    pub fn release(self) -> (P, T) {
        (self.pan, self.tilt)
    }

    fn drive(&mut self, to: (i32, i32)) -> Result<(), DeviceError> {
        let pan = self.pan_servo.duty(to.0, self.pan.max_duty_cycle()).ok_or(DeviceError::Unknown)?;
        let tilt = self.tilt_servo.duty(to.1, self.tilt.max_duty_cycle()).ok_or(DeviceError::Unknown)?;
        self.pan.set_duty_cycle(pan).map_err(|_| DeviceError::Fault)?;
        self.tilt.set_duty_cycle(tilt).map_err(|_| DeviceError::Fault)?;
        Ok(())
    }
}

impl<P: SetDutyCycle, T: SetDutyCycle> Device for Ptu<P, T> {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        if self.slew.is_some() {
            return Err(DeviceError::Busy);
        }
        let arg = value.args().first().map(|a| a.as_str());
        let to = match (value.state.as_str(), arg.and_then(heading)) {
            ("PointingTo", Some(to)) => to,
            _ => return Err(DeviceError::Unknown),
        };
        self.failed = false;
        if let Err(e) = self.drive(to) {
            self.failed = e == DeviceError::Fault;
            return Err(e);
        }
        let degrees = (to.0 - self.at.0).unsigned_abs() + (to.1 - self.at.1).unsigned_abs();
        let seconds = degrees.checked_div(self.degrees_per_second).unwrap_or(0);
        self.slew = Some(Slew { target: to, end: now.plus(Duration(i64::from(seconds) * 1_000_000)), shown: false });
        Ok(())
    }

    fn stop(&mut self, now: Time) {
        // A servo has no brake: it is sent to where it is estimated to be now, linearly along the slew.
        let Some(s) = self.slew.take() else { return };
        let total = s.end.0 - now.0;
        let here = if total <= 0 {
            s.target
        } else {
            let degrees = (s.target.0 - self.at.0).unsigned_abs() + (s.target.1 - self.at.1).unsigned_abs();
            let full = i64::from(degrees.checked_div(self.degrees_per_second).unwrap_or(0)) * 1_000_000;
            let done = (full - total).max(0);
            let lerp = |a: i32, b: i32| if full == 0 { b } else { a + ((i64::from(b - a) * done) / full) as i32 };
            (lerp(self.at.0, s.target.0), lerp(self.at.1, s.target.1))
        };
        self.failed = self.drive(here).is_err();
        self.at = here;
    }

    fn state(&mut self, now: Time) -> Value {
        if let Some(s) = &mut self.slew {
            if now < s.end || !s.shown {
                s.shown = true;
                let mut arg: heapless::String<16> = heapless::String::new();
                let _ = core::fmt::write(
                    &mut arg,
                    format_args!("{}", CellName('h', (i64::from(s.target.0), i64::from(s.target.1)))),
                );
                return value("PointingTo", Some(&arg));
            }
            self.at = s.target;
            self.slew = None;
        }
        if self.failed {
            return value(Value::FAILED, None);
        }
        let mut arg: heapless::String<16> = heapless::String::new();
        let _ =
            core::fmt::write(&mut arg, format_args!("{}", CellName('h', (i64::from(self.at.0), i64::from(self.at.1)))));
        value("At", Some(&arg))
    }
}

/// The camera trigger: the `Camera` timeline's device.
pub struct Camera<O, D> {
    trigger: O,
    delay: D,
    pulse_us: u32,
    exposure: Duration,
    /// The picture being taken and when it is done.
    busy: Option<(Value, Time, bool)>,
    failed: bool,
}

impl<O: OutputPin, D: DelayNs> Camera<O, D> {
    /// A trigger pulsed high for `pulse_us`, then `exposure` before the camera is free again.
    pub fn new(trigger: O, delay: D, pulse_us: u32, exposure: Duration) -> Self {
        Camera { trigger, delay, pulse_us, exposure, busy: None, failed: false }
    }

    pub fn release(self) -> (O, D) {
        (self.trigger, self.delay)
    }

    fn pulse(&mut self) -> Result<(), DeviceError> {
        self.trigger.set_high().map_err(|_| DeviceError::Fault)?;
        self.delay.delay_us(self.pulse_us);
        self.trigger.set_low().map_err(|_| DeviceError::Fault)
    }
}

impl<O: OutputPin, D: DelayNs> Device for Camera<O, D> {
    fn command(&mut self, value: &Value, now: Time) -> Result<(), DeviceError> {
        if self.busy.is_some() {
            return Err(DeviceError::Busy);
        }
        if !value.state.is("TakingPicture") || value.args().len() != 1 {
            return Err(DeviceError::Unknown);
        }
        self.failed = false;
        if let Err(e) = self.pulse() {
            // Leave the line low if it can be: a stuck-high trigger keeps shooting.
            let _ = self.trigger.set_low();
            self.failed = true;
            return Err(e);
        }
        self.busy = Some((*value, now.plus(self.exposure), false));
        Ok(())
    }

    fn stop(&mut self, _now: Time) {
        let _ = self.trigger.set_low();
        self.busy = None;
    }

    fn state(&mut self, now: Time) -> Value {
        if let Some((v, end, shown)) = &mut self.busy {
            if now < *end || !*shown {
                *shown = true;
                return *v;
            }
            self.busy = None;
        }
        value(if self.failed { Value::FAILED } else { "Idle" }, None)
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use core::convert::Infallible;
    use std::cell::RefCell;
    use std::rc::Rc;
    use std::string::{String, ToString};
    use std::vec::Vec;

    /// What the mocks saw, in order.
    type Trace = Rc<RefCell<Vec<String>>>;

    struct Pwm {
        name: &'static str,
        max: u16,
        trace: Trace,
    }

    impl embedded_hal::pwm::ErrorType for Pwm {
        type Error = Infallible;
    }

    impl SetDutyCycle for Pwm {
        fn max_duty_cycle(&self) -> u16 {
            self.max
        }
        fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
            self.trace.borrow_mut().push(std::format!("{} duty {duty}", self.name));
            Ok(())
        }
    }

    #[derive(Debug)]
    struct PinError;

    impl embedded_hal::digital::Error for PinError {
        fn kind(&self) -> embedded_hal::digital::ErrorKind {
            embedded_hal::digital::ErrorKind::Other
        }
    }

    struct Pin {
        trace: Trace,
        broken: bool,
    }

    impl embedded_hal::digital::ErrorType for Pin {
        type Error = PinError;
    }

    impl OutputPin for Pin {
        fn set_high(&mut self) -> Result<(), PinError> {
            self.trace.borrow_mut().push("high".into());
            if self.broken { Err(PinError) } else { Ok(()) }
        }
        fn set_low(&mut self) -> Result<(), PinError> {
            self.trace.borrow_mut().push("low".into());
            Ok(())
        }
    }

    struct Delay {
        trace: Trace,
    }

    impl DelayNs for Delay {
        fn delay_ns(&mut self, ns: u32) {
            self.trace.borrow_mut().push(std::format!("wait {ns} ns"));
        }
    }

    fn s(seconds: i64) -> Time {
        Time(seconds * 1_000_000)
    }

    fn v(text: &str) -> Value {
        Value::parse(text).unwrap()
    }

    fn ptu(trace: &Trace) -> Ptu<Pwm, Pwm> {
        let pan = Pwm { name: "pan", max: 20_000, trace: trace.clone() };
        let tilt = Pwm { name: "tilt", max: 20_000, trace: trace.clone() };
        Ptu::new(pan, tilt, (Servo::standard(0, 180), Servo::standard(0, 90)), 20, (0, 0))
    }

    #[test]
    fn degrees_map_to_pulse_widths_as_duty_cycles() {
        let servo = Servo::standard(0, 180);
        // 1 ms of 20 ms at 0 degrees, 1.5 ms at 90, 2 ms at 180: duty out of 20000 is the pulse in µs.
        assert_eq!(servo.duty(0, 20_000), Some(1000));
        assert_eq!(servo.duty(90, 20_000), Some(1500));
        assert_eq!(servo.duty(180, 20_000), Some(2000));
        assert_eq!(servo.duty(181, 20_000), None);
        assert_eq!(servo.duty(-1, 20_000), None);
        assert_eq!(servo.duty(90, 255), Some(19));
    }

    #[test]
    fn the_ptu_drives_both_servos_and_times_the_slew() {
        let trace = Trace::default();
        let mut ptu = ptu(&trace);
        assert_eq!(ptu.state(s(0)), v("At(h0-0)"));
        ptu.command(&v("PointingTo(h35-45)"), s(1)).unwrap();
        // 35 + 45 = 80 degrees at 20 per second: 4 s.
        assert_eq!(*trace.borrow(), ["pan duty 1194", "tilt duty 1500"]);
        assert_eq!(ptu.command(&v("PointingTo(h0-0)"), s(2)), Err(DeviceError::Busy));
        assert_eq!(ptu.state(s(2)), v("PointingTo(h35-45)"));
        assert_eq!(ptu.state(s(4)), v("PointingTo(h35-45)"));
        assert_eq!(ptu.state(s(5)), v("At(h35-45)"));
        assert_eq!(ptu.command(&v("PointingTo(h200-0)"), s(6)), Err(DeviceError::Unknown));
        assert_eq!(ptu.command(&v("GoingTo(w1-1)"), s(6)), Err(DeviceError::Unknown));
        assert_eq!(trace.borrow().len(), 2, "nothing driven for refused commands");
    }

    #[test]
    fn an_activity_that_takes_no_time_is_still_reported_once() {
        let trace = Trace::default();
        let mut ptu = ptu(&trace);
        ptu.command(&v("PointingTo(h0-0)"), s(3)).unwrap();
        assert_eq!(ptu.state(s(3)), v("PointingTo(h0-0)"));
        assert_eq!(ptu.state(s(3)), v("At(h0-0)"));
    }

    #[test]
    fn a_stopped_ptu_holds_where_it_is_estimated_to_be() {
        let trace = Trace::default();
        let mut ptu = ptu(&trace);
        ptu.command(&v("PointingTo(h80-0)"), s(0)).unwrap();
        ptu.stop(s(2));
        // Half of a 4 s slew: 40 degrees of pan.
        assert_eq!(ptu.state(s(2)), v("At(h40-0)"));
        assert_eq!(trace.borrow().last().map(String::as_str), Some("tilt duty 1000"));
        assert_eq!(trace.borrow()[2], "pan duty 1222");
    }

    #[test]
    fn the_camera_pulses_its_trigger_then_is_busy_for_the_exposure() {
        let trace = Trace::default();
        let pin = Pin { trace: trace.clone(), broken: false };
        let mut camera = Camera::new(pin, Delay { trace: trace.clone() }, 100, Duration(2_000_000));
        assert_eq!(camera.state(s(0)), v("Idle"));
        camera.command(&v("TakingPicture(f1)"), s(10)).unwrap();
        assert_eq!(*trace.borrow(), ["high", "wait 100000 ns", "low"]);
        assert_eq!(camera.command(&v("TakingPicture(f2)"), s(11)), Err(DeviceError::Busy));
        assert_eq!(camera.state(s(11)), v("TakingPicture(f1)"));
        assert_eq!(camera.state(s(12)), v("Idle"));
        assert_eq!(camera.command(&v("PointingTo(h0-0)"), s(13)), Err(DeviceError::Unknown));
    }

    #[test]
    fn a_trigger_that_fails_leaves_the_camera_failed_until_its_next_command() {
        let trace = Trace::default();
        let pin = Pin { trace: trace.clone(), broken: true };
        let mut camera = Camera::new(pin, Delay { trace: trace.clone() }, 100, Duration(2_000_000));
        assert_eq!(camera.command(&v("TakingPicture(f1)"), s(0)), Err(DeviceError::Fault));
        assert_eq!(*trace.borrow(), ["high", "low"]);
        assert!(camera.state(s(1)).is_failed());
        let (pin, delay) = camera.release();
        let mut camera = Camera::new(Pin { broken: false, ..pin }, delay, 100, Duration(0));
        camera.command(&v("TakingPicture(f1)"), s(2)).unwrap();
        assert_eq!(camera.state(s(2)).to_string(), "TakingPicture(f1)");
        assert_eq!(camera.state(s(2)).to_string(), "Idle");
    }
}
