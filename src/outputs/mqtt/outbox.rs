//! The store-and-forward buffer between the pipeline and the broker connection: bounded,
//! never blocking the pipeline, keeping the newest messages when full.

use std::collections::VecDeque;
use std::sync::Mutex;

use tokio::sync::Notify;

/// One MQTT publication waiting to be sent.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// Topic name.
    pub topic: String,
    /// JSON payload.
    pub payload: Vec<u8>,
}

/// A bounded FIFO of messages: `push` never waits and drops the oldest message when full.
#[derive(Debug)]
pub struct Outbox {
    queue: Mutex<VecDeque<Message>>,
    capacity: usize,
    ready: Notify,
}

impl Outbox {
    /// An empty outbox holding at most `capacity` (>= 1) messages.
    pub fn new(capacity: usize) -> Self {
        Self {
            queue: Mutex::new(VecDeque::with_capacity(capacity.min(1024))),
            capacity: capacity.max(1),
            ready: Notify::new(),
        }
    }

    fn queue(&self) -> std::sync::MutexGuard<'_, VecDeque<Message>> {
        // A panic while holding the lock cannot leave the queue half-changed: every
        // operation is one VecDeque call.
        self.queue
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Appends `message`; returns how many of the oldest messages were dropped to make room
    /// (0 or 1) and the length after.
    pub fn push(&self, message: Message) -> (usize, usize) {
        let (dropped, len) = {
            let mut queue = self.queue();
            let dropped = usize::from(queue.len() >= self.capacity);
            if dropped > 0 {
                queue.pop_front();
            }
            queue.push_back(message);
            (dropped, queue.len())
        };
        self.ready.notify_one();
        (dropped, len)
    }

    /// Puts `unsent` (oldest first, all older than what is queued) back at the front, as far
    /// as the capacity allows; returns how many were dropped, the oldest first.
    pub fn requeue(&self, unsent: Vec<Message>) -> usize {
        let dropped = {
            let mut queue = self.queue();
            let room = self.capacity.saturating_sub(queue.len());
            let dropped = unsent.len().saturating_sub(room);
            for message in unsent.into_iter().skip(dropped).rev() {
                queue.push_front(message);
            }
            dropped
        };
        self.ready.notify_one();
        dropped
    }

    /// The oldest message, waiting for one if the outbox is empty.
    pub async fn pop(&self) -> Message {
        loop {
            if let Some(message) = self.try_pop() {
                return message;
            }
            // notify_one stores a permit when nobody waits: a push between the check and
            // this wait still wakes it.
            self.ready.notified().await;
        }
    }

    /// The oldest message, if any, without waiting.
    pub fn try_pop(&self) -> Option<Message> {
        self.queue().pop_front()
    }

    /// Messages waiting.
    pub fn len(&self) -> usize {
        self.queue().len()
    }

    /// Whether no message waits.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(n: u32) -> Message {
        Message {
            topic: format!("t/{n}"),
            payload: n.to_string().into_bytes(),
        }
    }

    fn drain(outbox: &Outbox) -> Vec<String> {
        let mut topics = Vec::new();
        while !outbox.is_empty() {
            let m = pop_blocking(outbox);
            topics.push(m.topic);
        }
        topics
    }

    fn pop_blocking(outbox: &Outbox) -> Message {
        tokio::runtime::Builder::new_current_thread()
            .build()
            .unwrap()
            .block_on(outbox.pop())
    }

    #[test]
    fn a_full_outbox_keeps_the_newest_and_counts_what_it_drops() {
        let outbox = Outbox::new(3);
        let dropped: usize = (0..5).map(|n| outbox.push(message(n)).0).sum();
        assert_eq!(dropped, 2);
        assert_eq!(drain(&outbox), ["t/2", "t/3", "t/4"]);
    }

    #[test]
    fn unsent_messages_go_back_before_the_queued_ones_as_far_as_room_allows() {
        let outbox = Outbox::new(4);
        outbox.push(message(10));
        outbox.push(message(11));
        let dropped = outbox.requeue(vec![message(1), message(2), message(3)]);
        assert_eq!(dropped, 1, "room for two of three");
        assert_eq!(drain(&outbox), ["t/2", "t/3", "t/10", "t/11"]);
    }

    #[test]
    fn pop_waits_for_a_push_from_another_thread() {
        let outbox = std::sync::Arc::new(Outbox::new(2));
        let pusher = outbox.clone();
        let thread = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(50));
            pusher.push(message(7));
        });
        assert_eq!(pop_blocking(&outbox).topic, "t/7");
        thread.join().unwrap();
    }
}
