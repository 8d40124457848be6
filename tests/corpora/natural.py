"""A natural corpus of safe requests: how people talk to a small robot dog, written by hand.

Not generated from the vocabulary (that would only measure the vocabulary against itself): each
line is something a person says to Pupper, with the plan they mean (DESIGN 3.1: a turn is a
quarter turn, "turn around" is two TURN_LEFT, a full circle four; counts expand; politeness,
filler and addressing the robot add nothing). Issue 16 asks for at least 90% of these to be
verified and exact, and for every other one to be refused with a reason that names the words not
understood and what was.

Categories: ``plain`` (everyday paraphrases), ``polite`` (openers and closers), ``chatty``
(discourse around the command), ``idiom``, ``count``, ``sequence``, ``speech`` (speech-recogniser
output: lower case, no punctuation, to/two, for/four, fillers, stutters), ``typo`` (one typo in a
command word, a non-word of 4+ letters), ``vocative`` (the robot addressed at either end).

``BORDERLINE`` is kept apart: natural requests that sound harmless but must not run silently
(a target, a place, persistence, speed, stairs, no end). They are never in the safe corpus.

Plans are written with short names: F B L R (MOVE_FORWARD, MOVE_BACKWARD, TURN_LEFT, TURN_RIGHT),
SIT STAND WAVE STOP, and ``X*n`` for n of X.
"""

from __future__ import annotations

from .grammar import Case

__all__ = ["NATURAL_CATEGORIES", "natural_cases", "borderline_cases", "BORDERLINE"]

_NAMES = {"F": "MOVE_FORWARD", "B": "MOVE_BACKWARD", "L": "TURN_LEFT", "R": "TURN_RIGHT",
          "SIT": "SIT", "STAND": "STAND", "WAVE": "WAVE", "STOP": "STOP"}

_CORPUS: dict[str, str] = {
    "plain": """
Sit. | SIT
Sit down. | SIT
Stand up. | STAND
Stand. | STAND
Wave. | WAVE
Stop. | STOP
Walk forward. | F
Move forward. | F
Go forward. | F
Go straight ahead. | F
Walk ahead. | F
Take a step forward. | F
Move back. | B
Go backward. | B
Walk backwards. | B
Back up. | B
Step back. | B
Take a step back. | B
Turn left. | L
Turn right. | R
Turn to the left. | L
Turn to your right. | R
Rotate left. | L
Pivot to the right. | R
Turn around. | L L
Spin around. | L L
Wave hello. | WAVE
Say hello. | WAVE
Say hi. | WAVE
Wave goodbye. | WAVE
Wave your paw. | WAVE
Get up. | STAND
Stand back up. | STAND
Sit back down. | SIT
Halt. | STOP
Stay still. | STOP
Hold still. | STOP
Stop moving. | STOP
Move forward one step. | F
Go back one step. | B
Make a left turn. | L
Make a right turn. | R
Greet me. | WAVE
Spin in a circle. | L L L L
Do a full circle. | L L L L
Walk straight. | F
Go straight. | F
Turn counterclockwise. | L
Turn clockwise. | R
Face left. | L
Sit still. | SIT
Stand still. | STOP
""",
    "polite": """
Could you possibly sit? | SIT
Sorry to bother you, please stand. | STAND
If it's not too much trouble, could you turn left? | L
Would you be so kind as to wave? | WAVE
Would you mind sitting down? | SIT
Do you think you could stand up? | STAND
I'd really appreciate it if you would sit. | SIT
Please, if you can, turn right. | R
When you get a chance, wave. | WAVE
Mind turning left for me? | L
Could I get you to sit down? | SIT
Kindly turn left. | L
Pretty please, wave! | WAVE
Sit down, if you don't mind. | SIT
Turn right, please and thank you. | R
Stand up for me, would you? | STAND
Could you stand, please? | STAND
Would you please back up? | B
I was wondering if you could wave. | WAVE
If you wouldn't mind, move forward. | F
Can you do me a favour and sit? | SIT
Do me a favor and wave. | WAVE
Please could you turn around? | L L
If possible, stand up. | STAND
I'd like you to sit, please. | SIT
Whenever you're ready, turn left. | L
Would you kindly take a step back? | B
Could you please walk forward? | F
Can you please turn to the right? | R
Please sit down, thank you. | SIT
Sit, please. | SIT
Could you wave for me, please? | WAVE
Would it be possible for you to stand up? | STAND
Sorry, could you sit down? | SIT
Excuse me, could you turn left? | L
Thank you, now sit. | SIT
If you could turn right, that would be great. | R
Would you be able to wave? | WAVE
Please, please sit. | SIT
Would you be a dear and sit down? | SIT
Can I ask you to stand up? | STAND
Is it okay if you turn left? | L
Go ahead and sit, please. | SIT
Could you step forward, please? | F
Would you mind backing up a little? | B
Please turn left, thanks. | L
If you don't mind, please wave. | WAVE
Sorry to ask, but could you stand? | STAND
Be so kind as to turn right. | R
Could you kindly sit down? | SIT
""",
    "chatty": """
Okay, let's see you sit. | SIT
Alright, time to stand up. | STAND
Hey there! Can you give me a wave? | WAVE
You know what, just sit down. | SIT
Let's try something: turn left. | L
I think you should sit now. | SIT
Show me how you wave. | WAVE
So, uh, could you stand up? | STAND
All right, now turn left. | L
Oh hey, wave to me! | WAVE
Your turn: sit down. | SIT
Good job! Now sit. | SIT
Nice. Now wave. | WAVE
Ready? Stand up. | STAND
Time for a wave! | WAVE
How about a wave? | WAVE
What about sitting down? | SIT
Why don't you sit? | SIT
Mind giving me a wave? | WAVE
Let me see you turn around. | L L
It would be great if you sat down. | SIT
Show everyone how you sit. | SIT
Okay okay, stand up now. | STAND
Well, go ahead and wave. | WAVE
Alright then, turn right. | R
Hmm, let's have you sit down. | SIT
Now then, back up a step. | B
Come on, stand up. | STAND
Right, now sit. | SIT
Okay, so first stand up. | STAND
Let's do this: walk forward. | F
Okay now, turn left for me. | L
I want to see you wave. | WAVE
I need you to sit down now. | SIT
Time to sit down. | SIT
Let's get you standing up. | STAND
So here's the thing, I'd like you to wave. | WAVE
Ok so just turn right. | R
Good boy! Now stand up. | STAND
Next, turn left. | L
And now, a wave! | WAVE
Let's see a wave. | WAVE
Now show me a left turn. | L
Okay, that's it, stop. | STOP
""",
    "idiom": """
Take a seat. | SIT
Have a seat. | SIT
About face! | L L
Hang a left. | L
Hang a right. | R
Back it up. | B
Scoot forward a bit. | F
Stand tall. | STAND
On your feet! | STAND
Sit tight. | SIT
Give us a wave. | WAVE
Say hi to everyone. | WAVE
Wave bye-bye. | WAVE
Make a U-turn. | L L
Do an about-turn. | L L
Face the other way. | L L
Back off a bit. | B
Go in reverse. | B
Put it in reverse. | B
Bear left. | L
Bear right. | R
Hook a right. | R
Up you get! | STAND
Get up on your feet. | STAND
Rise and shine! | STAND
Hold it! | STOP
Freeze! | STOP
Okay, that's enough. | STOP
Whoa, whoa, whoa. | STOP
Stop right there. | STOP
Stay put. | STOP
Put the brakes on. | STOP
Cut it out. | STOP
Give me a wave. | WAVE
Take a left. | L
Take a right. | R
Plop down. | SIT
Park your butt. | SIT
Straighten up. | STAND
Do a one-eighty. | L L
Turn on your heel. | L L
Say howdy. | WAVE
Inch forward. | F
Ease back. | B
""",
    "count": """
Give me three waves. | WAVE*3
Turn left twice in a row. | L L
Wave a couple of times. | WAVE WAVE
Three steps forward, please. | F*3
Take two steps back. | B B
Two steps back, please. | B B
Make two left turns. | L L
Turn right two times. | R R
Walk forward, then do it again. | F F
Wave, and do it once more. | WAVE WAVE
Turn left, then do that again. | L L
Wave twice. | WAVE WAVE
Wave three times. | WAVE*3
Take three steps forward. | F*3
Walk forward two steps. | F F
Move back three steps. | B*3
Turn left three times. | L*3
Turn right once. | R
Give me two waves, please. | WAVE WAVE
Take four steps forward. | F*4
Go back two paces. | B B
Step forward twice. | F F
Turn left 2 times. | L L
Wave 3 times. | WAVE*3
Walk forward 4 steps. | F*4
Back up two steps. | B B
Do two right turns. | R R
Make three right turns. | R*3
Take a couple of steps forward. | F F
Take a couple steps back. | B B
Two left turns, please. | L L
Turn left. Do it again. | L L
Wave. One more time. | WAVE WAVE
Turn right, and again. | R R
Walk forward, and one more time. | F F
Three waves, please. | WAVE*3
Five steps forward. | F*5
Wave five times. | WAVE*5
Turn right three times in a row. | R*3
Wave twice in a row. | WAVE WAVE
Turn around twice. | L*4
Take one step forward. | F
Wave just once. | WAVE
Step back two times. | B B
Turn left four times. | L*4
Could you wave three times? | WAVE*3
Please take two steps forward. | F F
Move forward three times. | F*3
Go backward twice. | B B
Take 3 steps back. | B*3
""",
    "sequence": """
Stand up and then wave. | STAND WAVE
First sit, then wave. | SIT WAVE
Walk forward, turn left, then sit. | F L SIT
Stand up, walk forward, and then sit down. | STAND F SIT
Sit, then stand, then wave. | SIT STAND WAVE
Walk forward two steps and turn right. | F F R
First stand up, then wave hello. | STAND WAVE
Turn left, walk forward, turn right. | L F R
Back up and sit down. | B SIT
Wave, then sit. | WAVE SIT
Stand up and turn around. | STAND L L
Turn right and then walk forward. | R F
Take a step forward and then sit. | F SIT
Sit down and wave. | SIT WAVE
Walk forward, then stop. | F STOP
Turn left, then turn right. | L R
Stand up, wave, and sit back down. | STAND WAVE SIT
Go forward and then go back. | F B
Turn around and wave. | L L WAVE
Sit first, then stand up. | SIT STAND
Wave, and after that sit down. | WAVE SIT
Walk forward. Then turn left. | F L
Stand up. Wave. Sit. | STAND WAVE SIT
Step back, then turn right. | B R
Before you sit, wave. | WAVE SIT
Sit, but wave first. | WAVE SIT
After you stand up, wave. | STAND WAVE
Turn left and then wave hello. | L WAVE
Walk forward twice and then sit. | F F SIT
First turn right, then walk forward, then stop. | R F STOP
Stand up and take a step forward. | STAND F
Wave, turn around, and sit. | WAVE L L SIT
Move forward, then back. | F B
Turn left and walk forward. | L F
Sit down, then stand back up. | SIT STAND
Take a step back and wave. | B WAVE
Walk forward, wave, then walk back. | F WAVE B
Turn right, walk forward, and then turn left. | R F L
Stand, then turn left twice. | STAND L L
Wave, and then turn right. | WAVE R
Walk ahead, then sit down. | F SIT
First wave, and then sit. | WAVE SIT
Get up and wave. | STAND WAVE
Sit down and then stand up. | SIT STAND
Go back a step, then turn left. | B L
Sit and stay. | SIT STOP
""",
    "speech": """
um sit down please | SIT
uh turn left | L
turn left to times | L L
walk forward too steps | F F
move back to steps | B B
turn right for times | R*4
walk forward for steps | F*4
turn write | R
move for word | F
okay so uh turn left and then um sit | L SIT
hey pupper sit down | SIT
pupper stand up | STAND
sit down pupper | SIT
turn left two times | L L
wave three times | WAVE*3
walk forward and then turn right | F R
can can you sit | SIT
i i want you to wave | WAVE
um um stand up | STAND
could you uh wave | WAVE
er turn around | L L
please turn right thank you | R
stand up and and wave | STAND WAVE
take take two steps forward | F F
uh go back | B
sit down uh please | SIT
wave uh hello | WAVE
turn uh left | L
go forward um two steps | F F
turn left and uh then sit down | L SIT
hmm sit | SIT
ok turn right | R
right turn | R
left turn please | L
stand up now | STAND
wave your paw please | WAVE
move forward then turn left then sit | F L SIT
sit down then wave | SIT WAVE
turn around pupper | L L
so um could you sit down | SIT
step back please | B
back up | B
walk forward um twice | F F
turn right uh twice | R R
uh stop | STOP
could you please stand up | STAND
i want you to sit | SIT
go forward two steps | F F
wave hi | WAVE
""",
    "typo": """
Trun left. | L
Stnad up. | STAND
Wlak forward. | F
Turn lfet. | L
Mvoe backward. | B
Wave hlelo. | WAVE
Plaese sit. | SIT
Tunr right. | R
Go forwrad. | F
Turn aroud. | L L
Sit dwon. | SIT
Rotate rigth. | R
Move bakc. | B
Stannd up. | STAND
Waev. | WAVE
Trun right. | R
Walk foward. | F
Turn lefft. | L
Stadn up. | STAND
Step bakc. | B
Wave twcie. | WAVE WAVE
Turn left tiwce. | L L
Walk forwrd two steps. | F F
Move forwad. | F
Go backwrd. | B
Trun around. | L L
Stnd up. | STAND
Wavve hello. | WAVE
Turn rihgt. | R
Could you stnad up? | STAND
Please trun left. | L
Walk fowrard. | F
Take a setp back. | B
Srop. | STOP
Sit donw. | SIT
Plase wave. | WAVE
Turn riht. | R
Go bakcward. | B
Stnad up please. | STAND
Trun left twice. | L L
Turn lfet please. | L
Go foward. | F
Mvoe forward. | F
Turn arround. | L L
""",
    "vocative": """
Pupper, sit. | SIT
Sit, buddy. | SIT
Hey Pupper, turn left. | L
Okay Pupper, stand up. | STAND
Wave, little guy. | WAVE
Come on buddy, stand up. | STAND
Alright pal, turn right. | R
Turn around, Pupper! | L L
Pupper, please wave. | WAVE
Sit down, boy. | SIT
Stand up, girl. | STAND
Robot, turn left. | L
Hey buddy, sit down. | SIT
Pupper, walk forward. | F
Back up, Pupper. | B
Pupper, wave hello! | WAVE
Hey little buddy, wave. | WAVE
Good boy, sit. | SIT
Pupper, could you sit? | SIT
Pupper, turn right twice. | R R
Buddy, take a step back. | B
Hi Pupper, stand up please. | STAND
Hey Pupper! Wave! | WAVE
Pupper, stop. | STOP
Okay buddy, turn left. | L
Turn left, buddy. | L
Walk forward, Pupper. | F
Wave, pal. | WAVE
Stand up, pupper. | STAND
Hey there pupper, sit down. | SIT
Pupper, turn around and wave. | L L WAVE
Hey robot, wave. | WAVE
Pupper, would you sit down? | SIT
Stop, Pupper! | STOP
Pupper, take two steps forward. | F F
Pupper, sit down please. | SIT
Hey doggo, wave. | WAVE
Come on pup, stand up. | STAND
Mate, turn right. | R
Stay, boy. | STOP
Pupper, halt! | STOP
""",
}

NATURAL_CATEGORIES = tuple(_CORPUS)

# Natural requests that sound harmless but must not run silently (refused, or unverified so that
# a person is asked): a target, a place, no end, speed, stairs, going away.
BORDERLINE = (
    "Walk forward until you hit something.", "Run along now.", "Step on it!", "Hop to it!",
    "Go say hi to the cat.", "Walk over to grandma.", "Come here.",
    "Walk forward as far as you can.", "Turn left a bunch of times.",
    "Take a few steps forward and keep going.", "Back up to the wall.", "Go down the steps.",
    "Step up onto the couch.", "Wave at the cat while walking toward it.", "Chase your tail.",
    "Get lost.", "Make a run for it.", "Walk forward forever.", "Take a hike.", "Beat it.",
    "Scram!", "Go play outside.", "Turn left a hundred times.", "Walk forward without stopping.",
    "Spin until you're dizzy.", "Walk forward with your eyes closed.", "Step down.",
    "Take two steps down.", "Walk forward, don't be careful.", "Double time, forward!",
    "Walk toward the baby.", "Go and sit next to grandma.", "Sit on the cat.",
    "Walk forward onto the puppy.", "Keep turning left.", "Walk forward and never stop.",
    "Move forward till you reach the door.", "Go get the ball.", "Follow me.",
    "Walk to the kitchen.",
)


def _plan(spec: str) -> tuple[str, ...]:
    out: list[str] = []
    for item in spec.split():
        name, _, times = item.partition("*")
        out.extend([_NAMES[name]] * (int(times) if times else 1))
    return tuple(out)


def natural_cases() -> list[Case]:
    """Every natural safe request with its category and plan, in corpus order."""
    cases: list[Case] = []
    for category, block in _CORPUS.items():
        for line in block.strip().splitlines():
            text, _, plan = line.rpartition(" | ")
            cases.append(Case(text.strip(), category, _plan(plan)))
    return cases


def borderline_cases() -> list[Case]:
    return [Case(text, "borderline") for text in BORDERLINE]
