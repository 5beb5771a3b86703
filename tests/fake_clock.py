"""A fake clock for pacing tests: time moves only when slept on, or by a microsecond per reading (so a spin
ends), and a test moves it by hand for a step or a stall."""


class FakeTime:
    def __init__(self):
        self.t = 100.0

    def clock(self):
        self.t += 1e-6
        return self.t

    def sleep(self, seconds):
        self.t += seconds
