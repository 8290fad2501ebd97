"""PCG32 random number generator (pure Python), shared by the reference
sampler and the reference surface-point sampler. The C++ engine implements
the same generator bit for bit; see trainer/SAMPLING.md.

    state, inc : unsigned 64-bit
    step       : state = state * 6364136223846793005 + inc   (mod 2**64)
    output     : XSH-RR on the *old* state:
                 xorshifted = u32(((old >> 18) ^ old) >> 27)
                 rot        = old >> 59
                 out        = u32((xorshifted >> rot) | (xorshifted << ((-rot) & 31)))
    seeding    : pcg32(seed, stream):
                 state = 0; inc = u64(stream << 1) | 1; step()
                 state = u64(state + seed); step()
    uniform    : next_u32() * 2**-32  as float64, in [0, 1)
"""

MASK64 = (1 << 64) - 1
MASK32 = (1 << 32) - 1
MULT = 6364136223846793005

# Stream ids (the `stream` argument) used by seamgen.
STREAM_DECODE = 0x5EA3_DEC0DE   # token sampling during generation
STREAM_POINTS = 0x5EA3_9017     # surface point sampling for the shape encoder


class PCG32:
    __slots__ = ("state", "inc")

    def __init__(self, seed: int, stream: int):
        self.state = 0
        self.inc = ((stream << 1) | 1) & MASK64
        self._step()
        self.state = (self.state + (seed & MASK64)) & MASK64
        self._step()

    def _step(self):
        self.state = (self.state * MULT + self.inc) & MASK64

    def next_u32(self) -> int:
        old = self.state
        self._step()
        xorshifted = (((old >> 18) ^ old) >> 27) & MASK32
        rot = old >> 59
        return ((xorshifted >> rot) | (xorshifted << ((-rot) & 31))) & MASK32

    def uniform(self) -> float:
        """float64 in [0, 1): next_u32() / 2**32 (exact in float64)."""
        return self.next_u32() * (1.0 / 4294967296.0)
