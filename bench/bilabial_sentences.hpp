// The face benchmarks' English sentences, written for them: dense in p, b and m at word starts,
// ends and inside words, next to rounded and spread vowels, in clusters (mp, mb, pm) and at both
// ends of phrases.
#pragma once

namespace orate::bench {

inline constexpr const char* kBilabialSentences[] = {
    "Peter Piper picked a peck of pickled peppers.",
    "Bob brought a big blue bucket of berries to the bumpy boat.",
    "My mom made amazing plum pie for the party, maybe more.",
    "Please put the pumpkin pulp back in the brown paper bag.",
    "The baby bumped the lamp, and the bulb broke with a pop.",
    "Bring me the map, the mop and the pump by Monday morning.",
    "A bumblebee buzzed above the maple tree by the empty pub.",
    "Pam and Ben embraced beneath the umbrella in the plaza.",
    "Tim's number might be somewhere on the top shelf, by the lamp.",
    "Members of the public may submit problems by the tenth of the month.",
    "Bubbles popped, the pebbles bounced, and the puppy yelped in the mud.",
    "Imagine a map of Bombay, Mumbai and Pompeii, printed in purple.",
};

}  // namespace orate::bench
