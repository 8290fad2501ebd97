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
    uniform    : 53 random bits from two outputs, high word first (as the
                 engine's Pcg32::next_double in engine/src/model/rng.h):
                 hi = next_u32() >> 5; lo = next_u32() >> 6
                 u  = ((hi << 26) | lo) * 2**-53   (float64, in [0, 1))
"""

MASK64 = (1 << 64) - 1
MASK32 = (1 << 32) - 1
MULT = 6364136223846793005

# Stream ids (the `stream` argument) used by seamgen.
STREAM_POINTS = 0x5EED          # surface point sampling (the engine's Pcg32 default stream)
STREAM_DECODE = 0xDEC0DE        # token sampling during generation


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
        """float64 in [0, 1) with 53 random bits (two outputs, high word first)."""
        hi = self.next_u32() >> 5
        lo = self.next_u32() >> 6
        return ((hi << 26) | lo) * (1.0 / 9007199254740992.0)
