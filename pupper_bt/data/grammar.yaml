# The closed command grammar of the rule parser (pupper_bt/parsers/grammar.py reads it).
#
# A request is *verified* only when the whole utterance derives from this file: a frame (a
# greeting, the robot's name or politeness at the very start or end), clauses joined by
# connectives, each clause one intent below with typed slots. Anything else is unverified: the
# robot does not move for it without a person's yes.
#
# Template syntax (Home Assistant's hassil): (a|b) alternatives, [x] optional, <rule> expansion,
# {list} or {list:slot} a slot filled from a list. Words are written as the parser normalises
# them: lower case, apostrophes dropped ("don't" is dont). Sentence marks are one token: "." for
# . ! ... and "?" for anything with a question mark; "," for a comma (";" and ":" too).
#
# To add a phrasing, add one line to the list or rule it belongs to ("scoot" to walk_verb, say).
# Never add a target to a motion: "walk forward to/at/on/over X" must not derive for any X.
format: pupper_bt.grammar/1

# The other forms of command verbs, in one place: each phrase of the lists named here that starts
# with a verb gets the same phrase with the verb's gerund and past form, with the same value
# ("sit down" -> "sitting down", "sat down"; "back up" -> "backing up", "backed up"), for the frames
# that need them ("would you mind stepping back", "i'd appreciate it if you stood up").
forms:
  lists: [walk_verb, move_verb, turn_verb, motion_phrase, posture, gesture, stop]
  verbs:
    sit: [sitting, sat]
    stand: [standing, stood]
    turn: [turning, turned]
    step: [stepping, stepped]
    walk: [walking, walked]
    wave: [waving, waved]
    back: [backing, backed]
    move: [moving, moved]
    march: [marching, marched]
    trot: [trotting, trotted]
    pivot: [pivoting, pivoted]
    rotate: [rotating, rotated]
    spin: [spinning, spun]
    take: [taking, took]
    make: [making, made]
    do: [doing, did]
    get: [getting, got]
    stop: [stopping, stopped]
    halt: [halting, halted]
    say: [saying, said]
    give: [giving, gave]
    greet: [greeting, greeted]
    rise: [rising, rose]
    hang: [hanging, hung]

lists:
  # --- what moves the robot: phrase -> the commands it means --------------------------------
  # Verbs of walking: forward unless a direction follows ("walk back").
  walk_verb:
    walk: MOVE_FORWARD
    walks: MOVE_FORWARD
    walking: MOVE_FORWARD
    walked: MOVE_FORWARD
    march: MOVE_FORWARD
    marching: MOVE_FORWARD
    advance: MOVE_FORWARD
    advances: MOVE_FORWARD
    proceed: MOVE_FORWARD
    stroll: MOVE_FORWARD
    trot: MOVE_FORWARD
    trotting: MOVE_FORWARD
    pace forward: MOVE_FORWARD
    step: MOVE_FORWARD
    shuffle: MOVE_FORWARD
    creep: MOVE_FORWARD
    amble: MOVE_FORWARD
    saunter: MOVE_FORWARD
    mosey: MOVE_FORWARD
    take a step: MOVE_FORWARD
    take one step: MOVE_FORWARD
    take a single step: MOVE_FORWARD
    start walking: MOVE_FORWARD
    get walking: MOVE_FORWARD
  # Verbs of moving that need a direction ("move" alone is ambiguous).
  move_verb: [move, moves, moving, moved, go, goes, going, went, head, heads, drive, travel, shift, scoot, get moving,
              ease]
  turn_verb: [turn, turns, turning, turned, pivot, pivots, pivoting, rotate, rotates, rotating, spin,
              spins, spinning, swivel, face,
              veer, bank, steer, twist, swing, bear]
  # Where a walking or moving verb goes.
  move_direction:
    forward: MOVE_FORWARD
    forwards: MOVE_FORWARD
    ahead: MOVE_FORWARD
    onward: MOVE_FORWARD
    onwards: MOVE_FORWARD
    straight: MOVE_FORWARD
    straight ahead: MOVE_FORWARD
    straight forward: MOVE_FORWARD
    to the front: MOVE_FORWARD
    fwd: MOVE_FORWARD
    for word: MOVE_FORWARD
    for words: MOVE_FORWARD
    for ward: MOVE_FORWARD
    four word: MOVE_FORWARD
    foreword: MOVE_FORWARD
    back: MOVE_BACKWARD
    backward: MOVE_BACKWARD
    backwards: MOVE_BACKWARD
    back ward: MOVE_BACKWARD
    back wards: MOVE_BACKWARD
    in reverse: MOVE_BACKWARD
    to the back: MOVE_BACKWARD
    left: TURN_LEFT
    right: TURN_RIGHT
    to the left: TURN_LEFT
    to the right: TURN_RIGHT
    to your left: TURN_LEFT
    to your right: TURN_RIGHT
  # Where a turning verb turns (a turn is a quarter turn: around is two).
  turn_direction:
    left: TURN_LEFT
    right: TURN_RIGHT
    lefts: TURN_LEFT
    to the left: TURN_LEFT
    to the right: TURN_RIGHT
    to your left: TURN_LEFT
    to your right: TURN_RIGHT
    to my left: TURN_LEFT
    to my right: TURN_RIGHT
    left turn: TURN_LEFT
    right turn: TURN_RIGHT
    counterclockwise: TURN_LEFT
    counter clockwise: TURN_LEFT
    anticlockwise: TURN_LEFT
    anti clockwise: TURN_LEFT
    clockwise: TURN_RIGHT
    around: [TURN_LEFT, TURN_LEFT]
    round: [TURN_LEFT, TURN_LEFT]
    back: [TURN_LEFT, TURN_LEFT]
    backward: [TURN_LEFT, TURN_LEFT]
    the other way: [TURN_LEFT, TURN_LEFT]
    in a circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    in a full circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    a full circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    full circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    a full turn: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    all the way around: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
  # A direction said on its own ("left", "forward!", "then back").
  bare_direction:
    forward: MOVE_FORWARD
    forwards: MOVE_FORWARD
    ahead: MOVE_FORWARD
    onward: MOVE_FORWARD
    straight ahead: MOVE_FORWARD
    for word: MOVE_FORWARD
    for words: MOVE_FORWARD
    four word: MOVE_FORWARD
    foreword: MOVE_FORWARD
    back: MOVE_BACKWARD
    backward: MOVE_BACKWARD
    backwards: MOVE_BACKWARD
    back ward: MOVE_BACKWARD
    back wards: MOVE_BACKWARD
    reverse: MOVE_BACKWARD
    in reverse: MOVE_BACKWARD
    left: TURN_LEFT
    right: TURN_RIGHT
    to the left: TURN_LEFT
    to the right: TURN_RIGHT
  # Whole motion phrases.
  motion_phrase:
    back up: MOVE_BACKWARD
    backs up: MOVE_BACKWARD
    backing up: MOVE_BACKWARD
    back off: MOVE_BACKWARD
    back away: MOVE_BACKWARD
    backpedal: MOVE_BACKWARD
    retreat: MOVE_BACKWARD
    go in reverse: MOVE_BACKWARD
    move in reverse: MOVE_BACKWARD
    reverse: MOVE_BACKWARD
    go ahead: MOVE_FORWARD
    back and forth: [MOVE_BACKWARD, MOVE_FORWARD]
    backwards and forwards: [MOVE_BACKWARD, MOVE_FORWARD]
    take a left: TURN_LEFT
    hang a left: TURN_LEFT
    make a left: TURN_LEFT
    hook a left: TURN_LEFT
    make a left turn: TURN_LEFT
    take a left turn: TURN_LEFT
    do a left turn: TURN_LEFT
    a left turn: TURN_LEFT
    a left: TURN_LEFT
    left turn: TURN_LEFT
    take a right: TURN_RIGHT
    hang a right: TURN_RIGHT
    make a right: TURN_RIGHT
    hook a right: TURN_RIGHT
    make a right turn: TURN_RIGHT
    take a right turn: TURN_RIGHT
    do a right turn: TURN_RIGHT
    a right turn: TURN_RIGHT
    a right: TURN_RIGHT
    right turn: TURN_RIGHT
    about face: [TURN_LEFT, TURN_LEFT]
    u turn: [TURN_LEFT, TURN_LEFT]
    uturn: [TURN_LEFT, TURN_LEFT]
    do a u turn: [TURN_LEFT, TURN_LEFT]
    make a u turn: [TURN_LEFT, TURN_LEFT]
    face the other way: [TURN_LEFT, TURN_LEFT]
    half turn: [TURN_LEFT, TURN_LEFT]
    a half turn: [TURN_LEFT, TURN_LEFT]
    do a half turn: [TURN_LEFT, TURN_LEFT]
    half a turn: [TURN_LEFT, TURN_LEFT]
    full circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    a full circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    do a full circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    do a full turn: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    full rotation: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    about turn: [TURN_LEFT, TURN_LEFT]
    an about turn: [TURN_LEFT, TURN_LEFT]
    do an about turn: [TURN_LEFT, TURN_LEFT]
    one eighty: [TURN_LEFT, TURN_LEFT]
    a one eighty: [TURN_LEFT, TURN_LEFT]
    do a one eighty: [TURN_LEFT, TURN_LEFT]
    back it up: MOVE_BACKWARD
    put it in reverse: MOVE_BACKWARD
    full turn: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    a full turn: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    complete turn: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    a circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    in a circle: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    all the way around: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
    left turns: TURN_LEFT
    right turns: TURN_RIGHT
    # Idioms of driving: "swing a right", "bang a left", "pull a u turn".
    swing a left: TURN_LEFT
    swing a right: TURN_RIGHT
    bang a left: TURN_LEFT
    bang a right: TURN_RIGHT
    hang a u turn: [TURN_LEFT, TURN_LEFT]
    pull a u turn: [TURN_LEFT, TURN_LEFT]
    an about face: [TURN_LEFT, TURN_LEFT]
    do an about face: [TURN_LEFT, TURN_LEFT]
    inch forward: MOVE_FORWARD
    inch ahead: MOVE_FORWARD
    inch back: MOVE_BACKWARD
    inch backward: MOVE_BACKWARD
    inch backwards: MOVE_BACKWARD
    a full rotation: [TURN_LEFT, TURN_LEFT, TURN_LEFT, TURN_LEFT]
  # Turns counted as nouns ("make two left turns").
  turn_noun: {left turns: TURN_LEFT, right turns: TURN_RIGHT, left turn: TURN_LEFT,
              right turn: TURN_RIGHT, lefts: TURN_LEFT, rights: TURN_RIGHT}
  # Units of walking: "two steps" walks forward when no verb says otherwise.
  step_unit: {steps: MOVE_FORWARD, paces: MOVE_FORWARD, strides: MOVE_FORWARD,
              more steps: MOVE_FORWARD}
  one_step: {a step: MOVE_FORWARD, one step: MOVE_FORWARD, a single step: MOVE_FORWARD,
             a pace: MOVE_FORWARD, one pace: MOVE_FORWARD, another step: MOVE_FORWARD,
             one more step: MOVE_FORWARD}
  # A manner the robot keeps anyway (closed: speed and persistence are vetoed elsewhere).
  manner: [slowly, carefully, gently, slow, gentle, careful, softly, calmly, nicely, properly,
           safely, steadily, smoothly]
  # How much: fillers that ask for one step, no more.
  amount: [a little, a little bit, a bit, a tad, a little more, a bit more, just a bit,
           just a little, a tiny bit, a tiny little bit, a small step]

  # --- postures, gestures, stop ---------------------------------------------------------------
  posture:
    sit: SIT
    sits: SIT
    sitting: SIT
    sit down: SIT
    sitting down: SIT
    sits down: SIT
    sat: SIT
    sat down: SIT
    sit back down: SIT
    sit up: SIT
    sit still: SIT
    sit yourself down: SIT
    take a seat: SIT
    have a seat: SIT
    grab a seat: SIT
    be seated: SIT
    seat yourself: SIT
    stay seated: SIT
    stay sitting: SIT
    stay down: SIT
    sit tight: SIT
    plop down: SIT
    park it: SIT
    park your butt: SIT
    park your butt down: SIT
    sit your butt down: SIT
    pop a squat: SIT
    take a load off: SIT
    take a pew: SIT
    stand: STAND
    stands: STAND
    standing: STAND
    stand up: STAND
    standing up: STAND
    stands up: STAND
    stood: STAND
    stood up: STAND
    gets up: STAND
    stand back up: STAND
    stand tall: STAND
    stand up tall: STAND
    stand up straight: STAND
    stand upright: STAND
    stand on all fours: STAND
    get up on your feet: STAND
    rise and shine: STAND
    up you get: STAND
    upsy daisy: STAND
    ups a daisy: STAND
    get up: STAND
    get back up: STAND
    getting up: STAND
    rise: STAND
    rise up: STAND
    arise: STAND
    get on your feet: STAND
    get back on your feet: STAND
    get to your feet: STAND
    on your feet: STAND
    up on your feet: STAND
    back on your feet: STAND
    straighten up: STAND
  gesture:
    wave: WAVE
    waves: WAVE
    waving: WAVE
    waved: WAVE
    greets: WAVE
    greeting: WAVE
    greeted: WAVE
    say hello to: WAVE
    wave hello: WAVE
    wave hi: WAVE
    wave goodbye: WAVE
    wave bye: WAVE
    wave bye bye: WAVE
    say bye bye: WAVE
    do a wave: WAVE
    wave back: WAVE
    say hello: WAVE
    say hi: WAVE
    say hey: WAVE
    say howdy: WAVE
    say hiya: WAVE
    say goodbye: WAVE
    say bye: WAVE
    say good morning: WAVE
    say good afternoon: WAVE
    say good evening: WAVE
    say good night: WAVE
    say goodnight: WAVE
    greet: WAVE
    give a wave: WAVE
    give me a wave: WAVE
    give us a wave: WAVE
    give them a wave: WAVE
    a wave: WAVE
    the wave: WAVE
    wave your paw: WAVE
    wave a paw: WAVE
    wave your hand: WAVE
    wave your left paw: WAVE
    wave your right paw: WAVE
    wave your front paw: WAVE
    wave with your paw: WAVE
  # Whom a gesture is for (closed: people words only; never the target of a motion).
  recipient: [me, us, them, him, her, everyone, everybody, all, yall, you all, the kids, the children,
              the kid, the child, the baby, the camera, the guests, the class, the audience,
              the room, my friend, my friends, our guests, grandma, grandpa, mom, dad, mum,
              my mom, my dad, my grandma, my grandpa, the teacher, the students, the people,
              the crowd, the team, daddy, mommy, granny, nana, my sister, my brother, your fans,
              everyone here, folks,
              # animals: a gesture goes nowhere, so a pet may be waved at (never walked to)
              the dog, the puppy, the pup, the cat, the kitty, my dog, my cat, my puppy,
              my buddy, my pal]
  stop:
    stop: STOP
    stops: STOP
    stopped: STOP
    halt: STOP
    halts: STOP
    freeze: STOP
    hold still: STOP
    hold it: STOP
    hold your position: STOP
    hold position: STOP
    stay: STOP
    stay still: STOP
    stay put: STOP
    stay there: STOP
    stay here: STOP
    stand still: STOP
    keep still: STOP
    be still: STOP
    whoa: STOP
    woah: STOP
    enough: STOP
    thats enough: STOP
    quit it: STOP
    cease: STOP
    pause: STOP
    emergency stop: STOP
    e stop: STOP
    estop: STOP
    stop right there: STOP
    stop it: STOP
    stop that: STOP
    take a break: STOP
    put the brakes on: STOP
    cut it out: STOP
    knock it off: STOP
    hit the brakes: STOP
    hold it right there: STOP
    stay right there: STOP
    whoa there: STOP
    woah there: STOP
    come to a stop: STOP
    come to a halt: STOP
    come to a standstill: STOP
    enough fun: STOP
    thats enough for now: STOP
    thats enough for today: STOP
    enough for now: STOP
    enough for today: STOP
    hold up: STOP
    chill: STOP
    chill out: STOP
    thatll do: STOP
    that will do: STOP
    easy there: STOP
  # "stop moving", "stop turning": a stop, the motion named is what stops.
  stop_ing: [moving, walking, turning, spinning, rotating, going, waving, running, marching,
             that, everything, now]

  # --- counts ---------------------------------------------------------------------------------
  count_word: {one: 1, two: 2, three: 3, four: 4, five: 5, six: 6, seven: 7, eight: 8, nine: 9,
               ten: 10, eleven: 11, twelve: 12, twenty: 20, a couple of: 2, a couple: 2,
               couple of: 2, a pair of: 2, a few: 3, few: 3, a dozen: 12, zero: 0}
  # Speech recognisers write these for a count; they count only before a unit.
  count_homophone: {to: 2, too: 2, for: 4, won: 1}
  count_adverb: {once: 1, twice: 2, thrice: 3, one time: 1, a single time: 1, double: 2}
  times_unit: [times, time, x, reps, repetitions, rounds]
  # A count said as an adjective of a gesture ("give me a double wave").
  multiple: {double: 2}

  # --- joining clauses: each emits how the next clause relates to what came before -------------
  join_word:
    ",": comma
    ";": comma
    ":": colon  # a comma, and a sentence boundary for small talk ("Here's the thing: sit")
    and: and
    plus: and
    also: and
    as well as: and
    then: then
    after that: then
    afterwards: then
    afterward: then
    next: then
    next up: then
    finally: then
    lastly: then
    last: then
    followed by: then
    after which: then
    once done: then
    when done: then
    when youre done: then
    when you are done: then
    once youre done: then
    once you are done: then
    first: then
    first of all: then
    to start: then
    to begin: then
    start by: then
    begin by: then
    second: then
    secondly: then
    third: then
    thirdly: then
    so: then
    now: then
    but: but
    but then: but
    however: but
    after: after
    after you: after
    right after: after
    once you: after
    once youve: after
    once you have: after
    before: before
    before you: before
    right before: before
    before that: prev
    but first: prev
    but before that: prev
    first though: prev
    or: or
    or else: or
    ".": sentence
    "?": question

  sentence_mark: {".": sentence, "?": question, ":": colon}

  # How a first clause may be introduced ("Before you sit, wave.").
  lead_join: {next: then, then: then, before: before, before you: before, right before: before, after: then,
              after you: then, once you: then, once youve: then, once you have: then, first: then, first of all: then, to start: then,
              to begin: then, start by: then, begin by: then}

  # --- the frame: politeness, greetings, the robot addressed -----------------------------------
  # The robot's name and ways to address it: only at the very start or end of an utterance.
  # An address is [my] [adjective] noun [noun] ("my sweet little pupper", "pupper dear"): see the
  # rule <address>. Nouns of address only: never a pet or a person someone else is.
  vocative: ["\U0001F436", "\U0001F415", "\U0001F43E", pupper, puppy, pup, doggy, doggo, doggie,
             robot, robo, robot dog, robo dog, robodog, buddy, pal, mate, boy, girl,
             friend, good boy, good girl, little guy, little one, sweetie, champ, fella,
             dude, mister, sir, pupper bot, honey, hon, sweetheart, sweetie pie, cutie, cutie pie,
             darling, dear, my friend, my little pupper, kiddo, kid, bud, buddy boy, partner, pumpkin, love, sunshine, bestie,
             pups, sleepyhead, sleepy head]
  vocative_adjective: [little, good, sweet, big, old, dear, lovely, clever, cute, tiny, brave]
  greeting: [hello, hi, hey, howdy, hiya, greetings, good morning, good afternoon, good evening,
             hey there, hi there, hello there, yo, heya, morning, evening, afternoon, goodbye, bye,
             bye bye, see you, see ya, farewell, good night, goodnight, cheers]
  # Said before a request: "Could you possibly sit?"
  polite: [please, pls, plz, kindly, can you, could you, would you, will you, wont you, can u,
           could u, would u, would you please, could you please, can you please, will you please,
           would you mind, do you mind, would you be so kind as to, would you kindly,
           be so kind as to, i want you to, id like you to, i would like you to, i need you to,
           i wish you would, you should, you need to, you can, you could, you may, try to,
           try and, lets, let us, go ahead and, how about, how about you, what about,
           why dont you, why not, are you able to, is it possible to, is it possible for you to,
           if you can, if you could, make sure to, make sure you, be sure to, remember to,
           dont forget to, do not forget to, show me, let me see you, i want to see you,
           could you possibly, can you possibly, could you maybe, can you maybe, maybe, just,
           now, go on and, would you like to, do you want to, id love it if you would,
           i would love it if you would, id love for you to, please could you, please can you,
           please would you, quickly go and, go and, come on and, ok now, okay now, and now,
           could you just, can you just, would you just, also, then, time to, its time to,
           i think you should, could i ask you to, can i ask you to, may i ask you to,
           i would appreciate it if you would, id appreciate it if you would, be a dear and,
           be a good boy and, be a good girl and, be a good dog and, would you care to,
           feel free to, you may now, would it be possible to, if you would, gently, slowly,
           carefully, sorry to bother you but, ready to, get ready to, give me, show us, lets see,
           if you dont mind, if you wouldnt mind, do you think you could, do you think you can,
           could i get you to, can i get you to, is it okay if you, is it ok if you,
           id really appreciate it if you would, i would really appreciate it if you would,
           id really like you to, i really want you to, i really need you to, mind,
           i was wondering if you could, i wonder if you could, do me a favour and,
           do me a favor and, would it be possible for you to, would you be able to,
           could you be so kind as to, show me how you, show everyone how you, show us how you,
           time for, it would be great if you, it would be nice if you, lets have you,
           lets get you, pretty please,
           what i want is for you to, all i want is for you to, what i need is for you to,
           what id like is for you to, what i would like is for you to, lets try, can we try,
           could we try]
  # Said before the first clause only.
  opener: [ok, okay, okey, alright, all right, so, well, now, oh, hmm, sorry to bother you,
           excuse me, if you dont mind, if you would, when youre ready, when you are ready,
           if possible, pardon me, sorry, please, "yes", yeah, thank you, thanks, good job, great,
           nice, cool, come on, okay then, ok then, hey you, listen, alright then,
           so now, like, lets go, here we go, pretty please, when you get a chance,
           whenever you get a chance, when you have a moment, whenever youre ready,
           whenever you are ready, sorry to ask, sorry to ask but, sorry to bother you but,
           you know what, lets try something, lets do this, ready, now then, and now,
           listen up, listen carefully, oh okay, oh ok, okay cool, ok cool, thats it, that is it]
  # Said after the last clause only.
  closer: [please, thanks, thank you, thank you so much, thanks a lot, many thanks, for me,
           if you dont mind, if you can, if you could, if possible, when youre ready,
           when you are ready, that would be great, that would be lovely, that would be nice,
           would you, could you, will you, ok, okay, now, right now, right away, at once,
           please and thank you, if you would, good boy, good girl, good dog, good job,
           that is all, thats all, thats it, nothing else, as well, too, for us, for everyone,
           would you please, when you can, whenever youre ready, if you please, then,
           again, one more time, once more, one at a time, in a row, in succession, "yes",
           thank you very much, cheers, ta, much appreciated, i appreciate it,
           "\U0001F64F", "\U0001F60A", "\U0001F642", "\U0001F44D", "\u2764", "\U0001F44B"]

  # The parts of the request frame (rule <request>).
  modal: [can, could, would, will, wont, might, can not, cant, couldnt]
  hedge: [possibly, maybe, perhaps, just, kindly, please, now, also, still, like]
  thanks_word: [thank you, thanks, many thanks]

  # --- small talk: a sentence of these words alone asks for nothing (intent chat) --------------
  # Closed classes that cannot bear on motion: no verb, direction, count, negation, reference,
  # connective, being, object, place, spatial word, speed, persistence or number may be added.
  chat_interjection: [wow, yay, phew, ha, haha, hahaha, huh, hmm, hmmm, ah, aha, oh, ooh, oooh,
                      aw, aww, awww, alrighty, gosh, golly, jeez, yikes, whew, ugh, hurray, hooray,
                      yippee, wheee, oh boy, oh my, oh wow, omg,
                      goodness, my goodness, oh my god, oh my gosh, bravo, yep, oh man, oh yeah, woo, woohoo, hehe, lol,
                      ahh, wowza]
  chat_praise: [clever, smart, great, amazing, fantastic, neat, cute, adorable, nice, awesome, super,
                best, good, funny, silly, lovely, wonderful, brilliant, proud, happy, tired,
                excellent, perfect, beautiful, pretty, fun, fine, glad, impressive, incredible,
                terrific, marvelous, marvellous, splendid, fabulous, gorgeous, sleepy, bored,
                excited, weird, crazy, hilarious, delightful, thrilled, well done, good job,
                nice job, great job, good work, great work, nice work, job, work, weather, day,
                so much fun, the greatest, a star, a genius,
                a champ, a natural, a pro, interesting, cozy, warm, cold, lucky,
                # states and weather: nothing here names a place, a hazard, a size or a speed
                quiet, simple, easy, sweet, kind, brave, strong, busy, hungry, sad, shy, curious,
                cool, loud, noisy, sunny, cloudy, not bad,
                doing great, doing well, doing good, doing super, doing amazing, doing awesome,
                birthday, my birthday, proud of you, so proud of you, ready, awake, good at this,
                so good at this, great at this]
  chat_function: [i, im, i am, you, youre, you are, we, were, its, it, that, thats, this, is, are, was,
                  been, be, am, so, very, really, such, a, an, the, ever, too, just, quite, pretty,
                  kind of, sort of, totally, truly, absolutely, definitely, indeed, sure,
                  i think, i guess, i bet, i know, i love, arent, isnt, youve, ive, weve, what a]
  chat_marker: [anyway, anyways, honestly, basically, by the way, btw, well, so anyway, okay so,
                let me think, let me see, you know, i mean it, seriously, oh well, oh dear, in any case, whatever, sure thing,
                guess what, you know what, heres the thing, here is the thing, heres the plan,
                here is the plan, watch this, lets see what you can do, lets see what you got]
  # Social formulas said as a sentence of their own ("Nice to meet you!", "How are you?").
  chat_social: [nice to meet you, pleased to meet you, good to see you, great to see you,
                nice to see you, how are you, how are you doing, hows it going, how is it going,
                how have you been, whats up, you did it, we did it, you got it,
                that tickles, it works, that works, it worked, i love you, love you,
                i love you so much, love you so much, i missed you, missed you, i like that,
                i like it, i like you, thank goodness, sounds good, sounds great, makes sense,
                i see, got it, i get it, of course, i hope so, having fun,
                you did great, you did good, you did well, you did amazing,
                happy to see you, glad to see you, did you sleep well,
                did you have fun, are you ok, are you okay, can you hear me, do you like it,
                do you like that, lets get started, its me, it is me, its just me,
                thats my boy, thats my girl, atta boy, attaboy, atta girl, attagirl,
                whos a good boy, whos a good girl, who is a good boy, who is a good girl,
                what a good boy, what a good girl, such a good boy, such a good girl,
                i believe in you, thanks, thank you, thank you so much,
                # praise of the robot as a whole phrase (never "the dog" or "the robot" alone,
                # never "the best dog": a real dog may be near)
                the best robot, best robot, a good robot, a good boy, a good girl]
  # What the person is doing: activities that go nowhere and move nothing.
  chat_activity: [practicing, practising, practiced, practised, learning, trying, working,
                  thinking, listening, smiling, laughing, a demo, the demo, a test, the test,
                  a game]
  # No durations ("for the day", "for now"): after a command they say how long it goes on,
  # a period between or not ("Walk forward. For the day.").
  chat_time: [today, tonight, this morning, this evening, this afternoon, these days, lately]

  # --- references, corrections, refusals --------------------------------------------------------
  again: [again, one more time, once more, once again, one more, another time, same again,
          encore, do it again, do that again, do this again, repeat, repeat it, repeat that,
          repeat this, do the same, do the same thing, do the same again, and again,
          the same thing again, the same again, do it one more time, do that one more time,
          do it once more, do that once more, one more time please]
  reference: [do it, do that, do this, do the same, do the same thing, repeat, repeat it,
              repeat that, repeat this, repeats, the same thing, the same]
  undo: [i mean, i meant, no wait, wait no, wait, "no", nope, nah, scratch that, correction, oops,
         actually, actually no, no actually, on second thought, on second thoughts,
         change of plan, or rather, rather, no i mean, sorry i mean, sorry, my mistake, my bad,
         wait a second, hold on, hang on, let me rephrase, i take that back, strike that,
         instead]
  cancel: [never mind, nevermind, nvm, cancel, cancel that, cancel it, cancel everything,
           forget it, forget that, forget about it, disregard that, scrap that, scratch everything,
           actually never mind, undo, never mind that, never mind all that, never mind everything,
           forget all that, cancel all that, scratch all that, forget everything i said,
           no never mind, oh never mind]
  # What a clause does in place of a negated one ("don't hold still, stand up instead").
  instead: [instead, instead of that]
  # What a negation may cover: a command ("don't sit"); "instead of" / "rather than" a bare
  # direction too ("turn right instead of left"). A stop only when another command follows
  # "instead" ("never halt" alone asks to go on); never a reference ("never do that again").
  negation: {dont: ~, do not: ~, not: ~, never: ~, no need to: ~, you dont have to: ~,
             you dont need to: ~, forget: ~, forget about: ~, skip: ~, avoid: ~, no more: ~,
             shouldnt: ~, should not: ~, stop trying to: ~, please dont: ~, please do not: ~,
             dont you: ~, dont you dare: ~, instead of: instead, rather than: instead}
  # Filled at load: the phrases of commands a config adds (LIE_DOWN's "lie down") ...
  configured: {filled_at_load: "the phrases of the config's own commands (CommandConfig)"}
  # ... and the tricks and skills the robot does not have (a refusal said completely).
  trick: {filled_at_load: "the rule vocabulary's unsupported tricks and navigation"}

rules:
  count: "({number:count} [<times>] | ({count_word:count} | {count_homophone:count}) <times> | {count_adverb:count}) [in a row]"
  times: "{times_unit}"
  steps: "(({number:count} | {count_word:count} | {count_homophone:count}) {step_unit:default} | {one_step:default})"
  chat_word: "({chat_function} | <chat_content>)"
  chat_content: "({chat_interjection} | {chat_praise} | {chat_marker} | {chat_time} | {chat_social} | {chat_activity})"
  motion_amount: "(<count> | <steps> | {amount})"
  tail: "({manner} | {amount} | for me | now | right now | right away | please | {instead} | too | as well | again | at once | in a row | one more time)"
  clause_tail: "[<tail> [<tail>]]"
  polite: "({polite} | <request>) [,] [({polite} | <request>) [,]]"
  lead: "({greeting} | <address> | {opener} | {chat_interjection} | {chat_marker} | <preface>) [, | . | ? | :]"
  address: "[{vocative_adjective} [{vocative_adjective}]] {vocative} [{vocative}]"
  # Said before a request, built from parts: "sorry to bother you, but", "if it's okay with you".
  preface: "((sorry | so sorry) [to (bother | interrupt | trouble | ask) [you]] | excuse me | pardon me | {thanks_word} in advance | if ((its | it is | thats | that is) (okay | ok | alright | all right | fine) | you (dont | do not) mind) [with you] [by you] | if (you would | youd | you could) be so kind | if (its | it is | thats | that is) not too much (trouble | to ask)) [[,] but]"
  # The request frame: [please] modal you [please] [hedges], "may i ask you to", "i'd appreciate it
  # if you" (a past-tense clause follows: the verb lists hold the past forms).
  request: "([please] {modal} (you | u) | (may | can | could | might) i ask you to | (id | i would | i d) (appreciate it | be grateful | be so grateful | love it | like it) if (you [would | could] | youd) | it would be (great | nice | lovely | wonderful) if (you [would | could] | youd) | [{modal} (you | u)] be [a | an | my] [{vocative_adjective}] {vocative} and | (any chance | is there any chance) you (could | can | would)) [please] [{hedge} [{hedge}]]"

intents:
  # A motion clause has a verb, a direction, a count and a manner: NO target slot.
  motion:
    - "{walk_verb:default} [{move_direction:commands}] [<motion_amount>] [{move_direction:commands}] [{manner}]"
    - "{move_verb} {move_direction:commands} [<motion_amount>] [{manner}]"
    - "{move_verb} <motion_amount> {move_direction:commands} [{manner}]"
    - "{walk_verb:default} <motion_amount> [{move_direction:commands}] [{manner}]"
    - "take <steps> [{move_direction:commands}] [{manner}]"
  # Steps with no verb ("two steps forward"): a motion, but after a comma behind a counted
  # clause ("walk forward 2, 3 steps") a range or a correction, which grammar_plan.py refuses.
  steps:
    - "<steps> [{move_direction:commands}] [{manner}]"
    - "{motion_phrase:commands} [<motion_amount>] [{manner}]"
  turn:
    - "{turn_verb} {turn_direction:commands} [<count>] [{manner}]"
    - "{turn_verb} <count> {turn_direction:commands} [{manner}]"
    - "[make | take | do] ({count_word:count} | {number:count}) {turn_noun:commands}"
    - "[make | take | do] ({count_word:count} | {number:count}) (turns | quarter turns) {turn_direction:commands}"
    - "(make | take | do) (a | one) [quarter] turn {turn_direction:commands} [{manner}]"
    - "a quarter turn {turn_direction:commands} [{manner}]"
  direction:
    - "{bare_direction:commands} [<count>]"
    - "({count_word:count} | {number:count}) [more] {bare_direction:commands}"
  posture:
    - "{posture:commands} [<count>]"
    - "(go | come on and) {posture:commands}"
  gesture:
    - "{gesture:commands} [with (your | a | one) [front] paw] [(to | at | for) {recipient}] [<count>]"
    - "{gesture:commands} {recipient} [<count>]"
    - "[(give | show) [me | us | them | everyone] | do] ({count_word:count} | {number:count} | a {multiple:count}) {gesture:commands}"
  stop:
    - "{stop:commands}"
    - "{stop:commands} {stop_ing} [{move_direction}]"
  configured:
    - "{configured:commands} [<count>]"
  # "again", "do it again": the previous step once more.
  again:
    - "{again}"
  # "do that twice", "repeat it 3 times": the previous step that many times in all.
  repeat:
    - "{reference} <count>"
    - "repeat <count>"
  # "two more times": that many more.
  more:
    - "({count_word:count} | {number:count} | {count_homophone:count}) more [<times>]"
    - "({count_word:count} | {number:count}) more steps"
  # "make that three times": a new count for the previous step.
  recount:
    - "(make | change) (that | it) [to] (<count> | {count_word:count} | {number:count} | <steps>)"
    - "(make it | make that | instead make it) (<count> | {count_word:count} | {number:count})"
  # A count on its own ("wave. twice.", "Twice, wave."): it counts its neighbour.
  count:
    - "<count>"
  undo:
    - "{undo}"
  cancel:
    - "{cancel}"
  # "don't go anywhere", "do not move": nothing to do, said completely.
  stay:
    - "{negation} ({move_verb} | {walk_verb} | {turn_verb}) [anywhere | at all]"
    - "{negation} do anything"
  greet:
    - "{greeting} [<address>]"
  # Small talk said as its own sentence ("Wow, you're so clever."): asks for nothing. Only words of
  # the closed chat lists; grammar_plan.py refuses one that is not its own sentence.
  chat:
    # At least one word of content: "that", "the", "it" alone are never small talk.
    - "[{chat_function} [{chat_function} [{chat_function} [{chat_function}]]]] <chat_content> [[,] <chat_word> [[,] <chat_word> [[,] <chat_word> [[,] <chat_word> [[,] <chat_word> [[,] <chat_word> [[,] <chat_word>]]]]]]]"
  unsupported:
    - "[do | perform | try | show me] [a | an | some | the | your] {trick} [<count>]"

utterance:
  start: "[, | . | ?] [<lead> [<lead> [<lead>]]] [{lead_join:join} [,]]"
  clause: "[<polite>] [{negation:neg}] <body> <clause_tail>"
  # After a sentence mark a new sentence may open as an utterance does ("That was great. Alright,
  # turn left."): an interjection, a marker, an address, a preface.
  join: "([{join_word:join} [{join_word:join} [{join_word:join} [{join_word:join}]]]] | {sentence_mark:join} <lead> [<lead>] [{lead_join:join} [,]])"
  end: "[[,] {closer} [[,] [and] {closer}]] [[,] <address>] [{closer}] [. | ?] [. | ?]"
