//! [`Interrupt`]: a request to stop from outside a run or a part (Ctrl-C,
//! SIGTERM), which ends it early with its report written.

use tokio::sync::watch;

/// A request to stop, from outside the run or part (Ctrl-C or SIGTERM in
/// the command line).
/// Cloned freely; every clone sees the same request.
#[derive(Clone, Debug)]
pub struct Interrupt(Option<watch::Receiver<bool>>);

/// The sending side of an [`Interrupt`].
#[derive(Debug)]
pub struct InterruptTrigger(watch::Sender<bool>);

impl InterruptTrigger {
    /// Asks every part holding the interrupt to stop.
    pub fn interrupt(&self) {
        let _ = self.0.send(true);
    }
}

/// Two interrupts are equal when they hear the same trigger (or both never
/// fire).
impl PartialEq for Interrupt {
    fn eq(&self, other: &Interrupt) -> bool {
        match (&self.0, &other.0) {
            (None, None) => true,
            (Some(a), Some(b)) => a.same_channel(b),
            _ => false,
        }
    }
}

impl Default for Interrupt {
    fn default() -> Self {
        Interrupt::never()
    }
}

impl Interrupt {
    /// A new interrupt and its trigger.
    pub fn channel() -> (InterruptTrigger, Interrupt) {
        let (tx, rx) = watch::channel(false);
        (InterruptTrigger(tx), Interrupt(Some(rx)))
    }

    /// One that never fires.
    pub fn never() -> Interrupt {
        Interrupt(None)
    }

    /// Whether a stop was asked for.
    pub fn is_set(&self) -> bool {
        self.0.as_ref().is_some_and(|rx| *rx.borrow())
    }

    /// Waits until a stop is asked for (forever if it never is, or if the
    /// trigger is dropped without firing).
    pub async fn wait(&mut self) {
        let fired = match &mut self.0 {
            Some(rx) => rx.wait_for(|&stop| stop).await.is_ok(),
            None => false,
        };
        if !fired {
            std::future::pending::<()>().await;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn an_interrupt_reaches_every_clone() {
        let (trigger, mut a) = Interrupt::channel();
        let mut b = a.clone();
        assert!(!a.is_set());
        trigger.interrupt();
        a.wait().await;
        b.wait().await;
        assert!(b.is_set());
        let never = Interrupt::never();
        assert!(!never.is_set());
    }
}
