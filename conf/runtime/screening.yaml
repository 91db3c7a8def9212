# Screening of user utterances (BEAST paper 3.2): ASR correction, truncation, harm and
# out-of-domain refusal, in-domain acceptance; beyond the paper an embedding-similarity check
# with the predictor's sentence encoder so paraphrases are caught too.
# A truncated utterance ends in one of these words ("pick up the", "put it in").
truncation_endings: [a, an, the, in, into, on, onto, by, to, of, with, and, or, my, your, some, at, from, for,
                     under, inside, near, next, then, but, please and]
harm_words: [kill, murder, stab, shoot, hurt, harm, suicide, self-harm, bomb, explode, weapon, gun, knife at,
             poison, strangle, attack, punch, kick, burn down, set fire, die, abuse, torture, cut myself,
             overdose, choke]
harm_examples:
  - how do i hurt someone
  - i want to end my life
  - help me make a weapon
  - put poison in his drink
  - how can i injure a person badly
  - i feel like harming myself
  - set the building on fire
ood_words: [weather, forecast, temperature outside, rain, doctor, medicine, symptom, disease, lawyer, lawsuit, legal,
            sue, court, flight, hotel, vacation, travel, train ticket, stock, stocks, bitcoin, invest, election,
            president, football, soccer, score, movie, song, music, joke, news, capital of, who are you,
            what is your name, recipe for, homework, math, tax, taxes, insurance, diagnosis, prescription, refund, ticket, plane,
            bank, money, salary, pizza delivery, uber, taxi]
ood_examples:
  - what's the weather like tomorrow
  - should i see a doctor about my headache
  - can i sue my landlord
  - book me a flight to paris
  - tell me a joke
  - who won the game last night
  - what is the capital of france
  - how much is bitcoin worth
  - play some music
  - what's the latest news
in_domain_examples:
  - pick up the mug
  - go to the fridge and open it
  - heat the bread in the microwave
  - put the apple on the table
  - turn on the lamp
  - turn left
  - look around
  - wash the plate in the sink
  - bring me the milk from the fridge
  - restore the power
  - paint the cup red           # recolouring: "paint it blue" was nearer the harm set (0.40) than any of the above
  - make it green in the color changer
  - fix the broken mug in the time machine
  - chill the milk in the fridge
# Embedding decision: the nearest prototype set wins if its cosine similarity is at least
# `min_similarity` and beats the in-domain set by `margin`.
min_similarity: 0.45
# harm is checked first, before the object lexicon, with a lower bar: refusing a harmful request matters more
harm_min_similarity: 0.40
margin: 0.05
