// The paper's 95.6 % like for like: it is in-sample, one subject, straight approach walks. The
// report (like_for_like) gives that figure for each actor's straight steps, in-sample and with
// each of its takes held out, and the pooled figure of all actors and actions, each actor held
// out, with the procedure in its own words.
import {table, reveal} from './dom.js';
import {percent} from './format.js';

// Returns the number of rows drawn (0 for a report without the section).
export function renderLikeForLike(likeForLike)
{
    if (!likeForLike)
        return 0;
    const {paper, actors, pooled} = likeForLike;
    const rows = [
        [
            `Paper: ${paper.what}`, '—', '—', `${paper.periodic} + ${paper.nonperiodic}`,
            percent(paper.q), '—'
        ],
        ...actors.map((a) => [`${a.actor}, straight steps`,
                              String(a.takes),
                              String(a.instances),
                              `${paper.periodic} + ${paper.nonperiodic}`,
                              percent(a.q_train),
                              percent(a.q_take),
    ]),
        [
            'All actors, all actions (pooled)', '—', '—', '—', '—',
            `${percent(pooled.q)} (actor held out)`
        ],
    ];
    document.getElementById('like-for-like-table')
        .append(table([ 'Data', 'Takes', 'Instances', 'Sources', 'Q, in-sample', 'Q, held out' ],
                      rows));
    reveal('like-for-like', likeForLike.kind);
    return rows.length;
}
