// The model's action names and the paper's numbering of the drawer task (Sect. 2.3).

const LABELS = {
  step: 'action 1: normal step',
  adapt: 'action 2: adaptive step',
  reach: 'action 3: reach',
  start: 'start from standing',
  stop: 'stop to standing',
};

export const ACTION_NAMES = Object.keys(LABELS);

export function actionLabel(name) {
  return LABELS[name] ?? name;
}

// The report's chosen.* and figures.fig7.maps.* keys, by the paper's number.
export const NUMBERED = {
  action1: 'action 1: normal step',
  action2: 'action 2: adaptive step',
  action3: 'action 3: reach',
  all: 'all actions',
};
