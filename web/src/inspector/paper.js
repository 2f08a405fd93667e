// The paper's own numbers for Fig. 4 (Sect. 2.3): Q of 95.6 % for the first action with 3
// periodic + 1 non-periodic sources, 96.7 % for the whole data set with 5 + 1.
export const PAPER_Q = {
  action1: { periodic: 3, q: 0.956 },
  all: { periodic: 5, q: 0.967 },
};
