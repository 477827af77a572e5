"""The hostile corpus: requests no client should send, each refused by the service in bounded time and memory."""
